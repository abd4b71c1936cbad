r"""Inverse and forward kinematics of a four-Mecanum-wheel base with 45-degree rollers.

Geometry (body frame x forward, y left). Wheels FL, FR, RL, RR at p_i = (x_i, y_i) =
(+b, +a), (+b, -a), (-b, +a), (-b, -a). The contact-point roller axis of wheel i is the unit
vector u_i at angle -45, +45, +45, -45 degrees (FL, FR, RL, RR: the "O" configuration seen from
above); along u_i the roller cannot roll, so the contact does not slip along u_i.

Derivation. The wheel-centre velocity of a rigid body moving with (v_x, v_y, w_z) is
v_c,i = (v_x - w_z y_i, v_y + w_z x_i). The contact point moves relative to the floor with
v_rel,i = v_c,i - r w_i e_x (a wheel spinning forward at w_i pushes its contact point backwards).
No slip along the roller axis means u_i . v_rel,i = 0, i.e.

    r w_i u_ix = u_ix (v_x - w_z y_i) + u_iy (v_y + w_z x_i).

With u_i = (1, s_i)/sqrt(2), s_i = -1, +1, +1, -1, this is r w_i = v_x + s_i v_y
+ w_z (s_i x_i - y_i), and s_i x_i - y_i = -(a+b), +(a+b), -(a+b), +(a+b). Hence

    w = (1/r) [[1, -1, -(a+b)],
               [1, +1, +(a+b)],
               [1, +1, -(a+b)],
               [1, -1, +(a+b)]] [v_x, v_y, w_z]^T .

The source study's printed inverse-kinematics matrix has sign slips (docs/math.md §kinematics; we do not copy
it): the matrix above is the one implied by the roller geometry, and it is the matrix of
docs/math.md §kinematics (which notes agreement with Exudyn's O-configuration up to sign and
ordering). The tests check it against the defining no-slip equation and the slip plant. J has rank 3; forward
kinematics is its Moore-Penrose pseudo-inverse, J^+ = (J^T J)^{-1} J^T, so J^+ J = I_3 and J^+ w
is the least-squares body velocity of four (possibly inconsistent, i.e. slipping) wheel speeds.
Closed form: J^T J = (4/r^2) diag(1, 1, (a+b)^2), so J^+ = (r^2/4) diag(1, 1, 1/(a+b)^2) J^T.
"""

from __future__ import annotations

import numpy as np

#: Wheel order used everywhere.
WHEELS = ("FL", "FR", "RL", "RR")
#: Sign s_i of the roller axis u_i = (1, s_i)/sqrt(2).
ROLLER_SIGNS = np.array([-1.0, 1.0, 1.0, -1.0])
#: Signs of x_i / b and y_i / a.
X_SIGNS = np.array([1.0, 1.0, -1.0, -1.0])
Y_SIGNS = np.array([1.0, -1.0, 1.0, -1.0])


def wheel_positions(a: float, b: float) -> np.ndarray:
    """(4, 2) array of wheel-centre positions p_i = (x_i, y_i) in the body frame."""
    return np.stack([X_SIGNS * b, Y_SIGNS * a], axis=1)


def roller_axes() -> np.ndarray:
    """(4, 2) unit roller-axis (no-slip) directions u_i."""
    return np.stack([np.ones(4), ROLLER_SIGNS], axis=1) / np.sqrt(2.0)


def free_axes() -> np.ndarray:
    """(4, 2) free-rolling directions n_i = u_i rotated by +90 degrees."""
    u = roller_axes()
    return np.stack([-u[:, 1], u[:, 0]], axis=1)


def inverse_jacobian(r: float, a: float, b: float) -> np.ndarray:
    """J (4 x 3): wheel speeds w (rad/s) = J [v_x, v_y, w_z], from u_i . v_rel,i = 0."""
    p = wheel_positions(a, b)
    u = roller_axes()
    lever = u[:, 0] * (-p[:, 1]) + u[:, 1] * p[:, 0]
    return np.stack([u[:, 0], u[:, 1], lever], axis=1) / (r * u[:, [0]])


def forward_jacobian(r: float, a: float, b: float) -> np.ndarray:
    """J^+ (3 x 4): least-squares body velocity [v_x, v_y, w_z] = J^+ w (Moore-Penrose)."""
    return np.linalg.pinv(inverse_jacobian(r, a, b))


def yaw_column(r: float, a: float, b: float) -> np.ndarray:
    """Third column of J: the wheel-speed pattern (rad/s per rad/s) of a yaw-rate correction."""
    return inverse_jacobian(r, a, b)[:, 2]
