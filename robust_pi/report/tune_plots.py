"""plots/*.png of a tune run, legible at their size: every label inside the figure (tight
layout), the identified box's corners drawn as one band per controller (the range over the
corners, the nominal plant as the line) instead of one unlabelled line per corner.

* ``mu.png``: the robust-performance μ upper bound of both PIs on the design grid;
* ``sensitivity.png``: |S(e^{jωT})| = |1/(1 − P K)| (u = K y, genplant.pi_controller) at the corners;
* ``step.png``: heading after a 1 rad/s slip step at the plant input, y = P (u + d);
* ``heading_step.png``: heading after a small heading command r (u = K (y − r): y/r = −PK/(1 − PK)),
  linear, so the clamp of the correction is not modelled: a command small enough to stay below it.

Agg backend, no metadata: the bytes depend only on the data.
"""

from __future__ import annotations

import io

import control
import numpy as np

#: (name in the report, plot file) of the tune plots, in report order.
PLOTS = (("mu", "plots/mu.png"), ("sensitivity", "plots/sensitivity.png"), ("slip step", "plots/step.png"),
         ("heading command step", "plots/heading_step.png"))
HEADING_COMMAND_DEG = 5.0     #: the heading command of heading_step.png (deg)
SIZE = (6.4, 3.8)             #: figure size (inches) at DPI
DPI = 100
STYLES = (("tuned PI", "C0", "-"), ("traditional PI", "C1", "--"))


def plot_lines() -> list[str]:
    """The report's image lines, one per plot."""
    out = []
    for name, path in PLOTS:
        out += [f"![{name}]({path})", ""]
    return out[:-1]


def plots(problem, kp: float, ki: float, omega, mu_tuned, mu_base, only: tuple[str, ...] | None = None) -> dict[str, bytes]:
    """Every tune plot's PNG bytes (module docstring), or those of the files named in ``only`` (each plot
    depends on its own data alone, so a caller may draw them in parts, e.g. in two processes)."""
    import matplotlib

    matplotlib.use("Agg")
    gains = ((kp, ki), tuple(problem.baseline))
    draw = {"plots/mu.png": lambda: mu_png(omega, mu_tuned, mu_base),
            "plots/sensitivity.png": lambda: sensitivity_png(problem.loop, gains),
            "plots/step.png": lambda: slip_step_png(problem.loop, gains),
            "plots/heading_step.png": lambda: heading_step_png(problem.loop, gains)}
    unknown = sorted(set(only or ()) - set(draw))
    if unknown:
        raise ValueError(f"no tune plot {unknown[0]!r}; the plots are {list(draw)}")
    return {path: make() for path, make in draw.items() if only is None or path in only}


def mu_png(omega, mu_tuned, mu_base) -> bytes:
    fig, ax = _figure()
    for (label, color, style), mu in zip(STYLES, (mu_tuned, mu_base)):
        ax.semilogx(omega, mu, style, color=color, label=f"{label} (peak {np.max(mu):.3g})")
    ax.axhline(1.0, color="k", lw=0.8, label="μ = 1")
    ax.set(xlabel="frequency ω (rad/s)", ylabel="μ upper bound", title="robust-performance μ on the design grid")
    ax.legend(fontsize=8)
    return _png(fig)


def _corner_systems(loop, kp: float, ki: float):
    """(nominal, corners) loop transfer pieces: the plant P and the PI K (u = K y) at the period."""
    from robust_pi.tuning.genplant import pi_controller

    K = pi_controller(kp, ki, loop.period)
    return K, loop.nominal, tuple(loop.corners)


def _band(ax, x, nominal, others, label: str, color: str, style: str) -> None:
    """The range over the corners as a shaded band, the nominal plant's curve as the line."""
    stack = np.vstack(others)
    ax.fill_between(x, stack.min(axis=0), stack.max(axis=0), color=color, alpha=0.25, lw=0,
                    label=f"{label}: range over the {len(others)} corners")
    ax.plot(x, nominal, style, color=color, lw=1.2, label=f"{label}: nominal plant")


def sensitivity_png(loop, gains) -> bytes:
    T = loop.period
    w = np.logspace(-1, np.log10(0.99 * np.pi / T), 200)
    z = np.exp(1j * w * T)
    fig, ax = _figure()
    for (label, color, style), (kp, ki) in zip(STYLES, gains):
        K, nominal, corners = _corner_systems(loop, kp, ki)
        db = lambda P: 20 * np.log10(np.abs(1.0 / (1.0 - np.ravel(P(z)) * np.ravel(K(z)))))  # noqa: E731
        _band(ax, w, db(nominal), [db(P) for P in corners], label, color, style)
    ax.axhline(20 * np.log10(2.0), color="k", lw=0.6, ls=":", label="|S| = 2 (6 dB)")
    ax.set(xscale="log", xlabel="frequency ω (rad/s)", ylabel="|S| (dB)",
           title="sensitivity on the identified (k, τ) box")
    ax.legend(fontsize=7, loc="lower right")
    return _png(fig)


def _step(system, t) -> np.ndarray:
    return np.ravel(control.step_response(system, T=t).outputs)


def slip_step_png(loop, gains) -> bytes:
    t = np.arange(0.0, 1.0, loop.period)
    fig, ax = _figure()
    for (label, color, style), (kp, ki) in zip(STYLES, gains):
        K, nominal, corners = _corner_systems(loop, kp, ki)
        y = lambda P: np.degrees(_step(control.feedback(P, K, sign=+1), t))  # noqa: E731   y = P (u + d), u = K y
        _band(ax, t, y(nominal), [y(P) for P in corners], label, color, style)
    ax.axhline(0.0, color="k", lw=0.5)
    ax.set(xlabel="time t (s)", ylabel="heading deviation (deg)", title="heading after a 1 rad/s yaw-rate slip step")
    ax.legend(fontsize=7)
    return _png(fig)


def heading_step_png(loop, gains) -> bytes:
    t = np.arange(0.0, 2.0, loop.period)
    fig, ax = _figure()
    for (label, color, style), (kp, ki) in zip(STYLES, gains):
        K, nominal, corners = _corner_systems(loop, kp, ki)
        y = lambda P: HEADING_COMMAND_DEG * _step(control.feedback(-(P * K), 1), t)  # noqa: E731  y/r = −PK/(1 − PK)
        _band(ax, t, y(nominal), [y(P) for P in corners], label, color, style)
    ax.axhline(HEADING_COMMAND_DEG, color="k", lw=0.6, ls=":", label=f"command {HEADING_COMMAND_DEG:g}°")
    ax.set(xlabel="time t (s)", ylabel="heading (deg)",
           title=f"heading after a {HEADING_COMMAND_DEG:g}° heading command (linear loop)")
    ax.legend(fontsize=7, loc="lower right")
    return _png(fig)


def _figure():
    import matplotlib.pyplot as plt

    return plt.subplots(figsize=SIZE)


def _png(fig) -> bytes:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.tight_layout()          # labels inside the figure (one layout pass: cheaper than constrained layout)
    fig.savefig(buf, format="png", dpi=DPI, metadata={"Software": None})
    plt.close(fig)
    return buf.getvalue()
