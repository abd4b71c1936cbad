"""The study's baseline method: full-order μ-synthesis by classical D-K iteration (w-plane H∞ K step
by SLICOT SB10FD, per-frequency D scalings fitted by stable minimum-phase filters); ``iteration.py``
runs it, the other modules are its steps (``wplane``, ``hinf``, ``scale``, ``fit``, ``verify``)."""
