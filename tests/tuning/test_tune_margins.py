"""Corner loop margins (robust_pi.tuning.margins) against python-control on the development loop."""

from __future__ import annotations

import control
import numpy as np

from dev_heading import dev_loop
from robust_pi.tuning.margins import corner_margins


def _pi(kp, ki, T):
    return control.tf([kp + ki * T, -kp], [1.0, -1.0], T)     # Kp + Ki T/(1 - z^-1)


def test_margins_match_python_control():
    loop = dev_loop()
    kp, ki = 8.0, 6.0
    m = corner_margins(loop, kp, ki)
    peaks, pms = [], []
    for G in loop.corners:
        L = control.tf(G) * _pi(kp, ki, loop.period)
        S = control.feedback(1, L)
        w = np.geomspace(1e-2, np.pi / loop.period, 8000)
        peaks.append(np.max(np.abs(S(np.exp(1j * w * loop.period)))))
        pms.append(control.stability_margins(control.frd(L, w), method="frd")[1])
    assert m.stable
    assert abs(m.peak_sensitivity - max(peaks)) < 2e-3 * max(peaks)       # grid of 4000 vs 8000 points
    assert abs(m.phase_margin_deg - min(pms)) < 0.5                       # degrees, grid resolution
    assert m.worst_corner == int(np.argmax(peaks))


def test_an_aggressive_pi_is_flagged_unstable_on_a_corner():
    loop = dev_loop()
    kp, ki = 80.0, 2000.0
    m = corner_margins(loop, kp, ki)
    poles = [np.max(np.abs(control.feedback(control.tf(G) * _pi(kp, ki, loop.period), 1).poles())) for G in loop.corners]
    assert (not m.stable) == (max(poles) >= 1.0)
    assert not m.stable
