"""``robust-pi identify``: the heading model from a robot's recorded log (docs/identify.md).

A thin adapter: read and validate the log (robust_pi.uncertain.identification.log), fit the heading model at the
scenario's control period (robust_pi.uncertain.identification.log_identify), write DIR/plant.json
(``robust-pi/heading-model@1``), DIR/report.md and DIR/fit.png, all at the end.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Optional

import typer

from robust_pi.cli.options import OutDir, QuietProgress
from robust_pi.errors import BadInputError
from robust_pi.io.atomic import OutputSet, dumps_json

HELP = """Fit the heading model k e^(-s delay)/(s (tau s + 1)) to a recorded log.

LOG.csv has one row per control period (the scenario's, e.g. 5 ms) and
each run starts at rest. Minimal layout: t_s, correction_rad_s, yaw_deg
[, run] -- t_s time (s), increasing by the control period;
correction_rad_s the yaw-rate correction u applied from that instant
(rad/s); yaw_deg the yaw the firmware measured at that instant (deg);
run optional, consecutive rows with equal values form one run.
simulate's traces.csv is also read (t_s, heading_output_rad_s,
heading_measured_deg; one run per manoeuvre and run).

Recommended excitation (docs/identify.md): heading PI off (or its output
overridden), cruising straight at 0.3 m/s; u = 0 for 0.5 s, then a PRBS
(or small steps) on the correction, each level held 0.1-0.3 s, amplitude
0.25-0.4 rad/s (below the linear limit the report states), 5-10 s per
run, u = 0 for the last 0.5 s; 3 or more runs (loads, floors, batteries).

Writes DIR/plant.json (robust-pi/heading-model@1: k, tau_s, delay_s with
nominal and range, period_s, residual, source {log, sha256, runs}),
DIR/report.md (the fit, the amplitude range, the linear-regime verdict)
and DIR/fit.png. Then: robust-pi tune --plant DIR/plant.json.

Exit codes: 0 written (a log that leaves the linear regime is a warning
in the report and on standard error); 2 bad input (the message names the
file, line and column; nothing is written); 3 numerical failure of the fit.
"""


def register(app: typer.Typer) -> None:
    app.command("identify", help=HELP)(identify)


def identify(
    log: Annotated[Path, typer.Argument(help="The recorded log (CSV, see above).")],
    scenario: Annotated[Optional[Path], typer.Option(help="Scenario TOML (default: the shipped mecanum-heading-v1): its control period and limits.")] = None,
    out: OutDir = Path("robust-pi-identify"),
    quiet: QuietProgress = False,
    json_out: Annotated[bool, typer.Option("--json", help="Machine-readable result on standard output.")] = False,
) -> None:
    from robust_pi.cli.identify_report import fit_png, report_markdown, verdict
    from robust_pi.scenario import default_scenario_path, load_scenario
    from robust_pi.uncertain.identification.heading_model import model_document
    from robust_pi.uncertain.identification.log import read_log
    from robust_pi.uncertain.identification.log_identify import identify_log

    loaded = load_scenario(scenario if scenario is not None else default_scenario_path())
    recorded = read_log(log, loaded.firmware.control_period.value)
    ident = identify_log(recorded, loaded)
    document = model_document(ident.model, scenario=loaded.name, **_provenance(ident))
    files = OutputSet(out)
    files.add_json("plant.json", document)
    files.add_text("report.md", report_markdown(recorded, ident, loaded))
    files.add_bytes("fit.png", fit_png(recorded, ident))
    try:
        files.commit()
    except OSError as exc:
        raise BadInputError(f"cannot write the outputs ({exc.strerror}: {exc.filename})", source=str(out),
                            key="--out") from None
    if json_out:
        typer.echo(dumps_json({"plant": document, "linear": ident.linear, "out": str(out)}), nl=False)
    if not ident.linear:
        typer.echo("robust-pi: warning: " + verdict(ident).replace("**", ""), err=True)
    elif not quiet and not json_out:
        m = ident.model
        typer.echo(f"k = {m.k.nominal:.4g}, tau = {m.tau.nominal * 1e3:.4g} ms, delay = {m.delay.nominal * 1e3:.4g} ms "
                   f"(residual {m.residual:.3g}); wrote {out}/plant.json, report.md, fit.png", err=True)


def _provenance(ident) -> dict:
    fits = [{"label": a.label, "k": r.fit.k, "tau_s": r.fit.tau, "delay_s": r.fit.delay,
             "residual": r.run_residuals[0], "sigma": {"k": r.sigma[0], "tau_s": r.sigma[1], "delay_s": r.sigma[2]}}
            for r, a in zip(ident.runs, ident.amplitudes)]
    amplitude = [{"label": a.label, "peak_rad_s": a.peak, "p95_rad_s": a.p95, "largest_step_rad_s": a.step,
                  "peak_yaw_acceleration_rad_s2": a.acceleration,
                  "clamp_samples": a.clamp_hits, "pwm_saturated_samples": a.pwm_saturated, "beyond": list(a.beyond)}
                 for a in ident.amplitudes]
    lim = ident.limits
    regime = {"linear": ident.linear, "heading_clamp_rad_s": lim.clamp, "step_limit_rad_s": lim.step,
              "pwm_step_limit_rad_s": lim.pwm_step, "torque_step_limit_rad_s": lim.torque_step,
              "yaw_acceleration_limit_rad_s2": lim.alpha_max, "yaw_acceleration_limit_heavy_rad_s2": lim.alpha_heavy}
    return {"fits": fits, "amplitude": amplitude, "linear_regime": regime}
