"""Runs of an identification in which the robot did not turn: the scenario's values are at fault.

With traction, the body's yaw rate follows the wheel-speed loops' command kinematically, so the
step fit's gain k is 1 up to the gyro scale error (a few %) and slip (the shipped scenarios'
identifications fit k >= 0.79 on every run, robust_pi/data/plants/). A run whose fitted gain is
below ``TURN_GAIN`` of that, or whose response has no yaw rate at all (fits.NoYawResponse), lost
traction (mu N too small for the wheels' torque, e.g. a near-zero floor.mu) or does not turn for
another reason of its parameters: the first-order class then describes noise, not the plant. This
is bad input (exit 2, docs/cli.md §exit-codes): the scenario's ranges contain a robot the heading
PI cannot steer, and the message names the scenario file, the run and its parameter values.
"""

from __future__ import annotations

from robust_pi.errors import BadInputError

#: a run turning at less than a tenth of the commanded yaw rate did not turn (module docstring)
TURN_GAIN = 0.1
#: the parameter named first: the floor's roller-axis friction bounds the traction mu N
TRACTION = ("floor.mu",)


def run_values(scenario, conditions: dict) -> str:
    """The run's values of the scenario's parameters by key path, SI: floor.mu, those with a range, the rest."""
    params = scenario.parameters()
    first = [p for p in TRACTION if p in params]
    ranged = [p for p, q in params.items() if q.hi > q.lo and p not in first]
    fixed = [p for p in params if p not in first + ranged]

    def unit(p):
        return "" if params[p].unit == "1" else f" {params[p].unit}"

    return ", ".join(f"{p} = {conditions[p]:.4g}{unit(p)}" for p in first + ranged + fixed if p in conditions)


def not_turned(scenario, label: str, conditions: dict, gain: float | None) -> BadInputError:
    """The exit-2 error for run ``label`` (``gain`` None: no yaw rate at all)."""
    measured = "no yaw rate at all" if gain is None else f"a yaw-rate gain k = {gain:.3g}"
    patch = " (front-left wheel on the low-mu patch)" if conditions.get("low_mu_patch") else ""
    return BadInputError(
        f"the robot did not turn in identification run '{label}'{patch}: {measured} for the commanded yaw-rate step, "
        f"below {TURN_GAIN} of it (traction lost or no steering), so its heading plant cannot be identified; "
        f"its parameter values (SI): {run_values(scenario, conditions)}; try: raise floor.mu (and the patches' mu) "
        f"or narrow the ranges that take the robot there (lower robot.mass, higher motor torque), then run again",
        source=scenario.source)


def require_turned(scenario, labels, conditions, fits) -> None:
    """Raise ``not_turned`` for the first run whose fit (None: no yaw rate) has k below TURN_GAIN."""
    for i, fit in enumerate(fits):
        if fit is None or fit.k < TURN_GAIN:
            label = labels[i] if i < len(labels) else f"run {i}"
            raise not_turned(scenario, label, conditions[i], None if fit is None else fit.k)
