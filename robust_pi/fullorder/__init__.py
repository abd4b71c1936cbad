"""The study's baseline method: full-order μ-synthesis by classical D-K iteration (w-plane H∞ K step
by SLICOT SB10FD, per-frequency D scalings fitted by stable minimum-phase filters); ``iteration.py``
runs it, the other modules are its steps (``wplane``, ``hinf``, ``scale``, ``fit``, ``verify``).
A full-order tune run (``run.py``: design, grid μ of the three loops, certificate, validation) and
its typed outcome (``outcome.py``); the design as ``compare`` reuses it (``design.py``, through the
D-K disk cache ``cache.py``)."""
