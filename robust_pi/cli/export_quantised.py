"""``export-c``'s re-check of the named certificate with the gains the generated C really runs.

For fixed gains whose gains file names a certificate (which ``read_export_spec`` has already
checked: valid, about these gains, goal met or overridden), rebuild the certified loop from the
scenario and the formulation the gains record (provenance name and sha256; the shipped
formulation of that name, or ``--formulation``) and prove the certificate's own inequalities for
the loop with float32 or Q16.16 gains (robust_pi.tuning.quantised). Not valid, or a certificate
about another loop than the one the scenario and formulation build: refused like any other
mismatch (exit 2 naming both files) unless --allow-mismatch. Nothing to re-check (a schedule, no
certificate): None. No formulation to rebuild the loop with (none given, none shipped under the
recorded name and sha256): not re-checked, and the output says so (``NotRechecked``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from robust_pi.errors import BadInputError
from robust_pi.io.belonging import named_certificate, refuse_unless
from robust_pi.io.digest import sha256_file
from robust_pi.io.jsonio import load_json


@dataclass(frozen=True)
class NotRechecked:
    """Why the certificate was not re-checked with the exported gains."""

    reason: str


def recheck_for_export(gains_path: Path, scenario_path: Path, formulation_path: Path | None, *,
                       fixed_point: bool, allow: bool):
    """(QuantisedCheck or None, override words or None) for ``export-c`` (module docstring)."""
    from robust_pi.formulation.loader import load_formulation
    from robust_pi.scenario import load_scenario
    from robust_pi.tuning.pipeline import build_problem
    from robust_pi.tuning.quantised import recheck_quantised

    document = load_json(gains_path)
    certificate = named_certificate(gains_path)
    if document.get("kind") != "fixed" or certificate is None:
        return None, None
    provenance = document.get("provenance") or {}
    formulation_path = formulation_path or _shipped_formulation(provenance)
    if formulation_path is None:
        return NotRechecked(f"the gains name no shipped formulation with the recorded sha256 "
                            f"({provenance.get('formulation')!r}); give it with --formulation"), None
    scenario = load_scenario(scenario_path)
    problem = build_problem(scenario, load_formulation(formulation_path), seed=int(provenance.get("seed", 0)),
                            scenario_sha256=sha256_file(scenario_path))
    representation = "q16.16" if fixed_point else "float32"
    try:
        check = recheck_quantised(problem, load_json(certificate), representation, source=str(certificate))
    except BadInputError as exc:          # a certificate about another loop
        words = f"certificate {certificate} named by gains {gains_path} cannot be re-checked with the exported gains: {exc}"
        return NotRechecked(str(exc)), refuse_unless(words, allow, source=str(gains_path), key="certificate")
    words = None
    if not check.report.valid:
        words = (f"certificate {certificate} named by gains {gains_path} does not prove the loop with the "
                 f"{representation} gains the C runs ({check.report.failures[0]})")
    return check, refuse_unless(words, allow, source=str(gains_path), key="certificate")


def _shipped_formulation(provenance: dict) -> Path | None:
    """The shipped formulation the provenance names, if its sha256 is the recorded one."""
    from robust_pi.formulation.loader import default_formulation_path

    name, digest = provenance.get("formulation"), provenance.get("formulation_sha256")
    if not isinstance(name, str):
        return None
    path = default_formulation_path().parent / f"{name}.toml"
    return path if path.is_file() and sha256_file(path) == digest else None


def quantised_comment(check) -> str:
    """A C comment stating what the re-check proved ('' when nothing was re-checked)."""
    if check is None:
        return ""
    if isinstance(check, NotRechecked):
        return f"/* Certificate NOT re-checked with the gains this file runs: {check.reason.replace('*/', '* /')}. */\n"
    verdict = f"valid ({len(check.report.lines)} inequalities proven)" if check.report.valid else "NOT valid"
    return (f"/* Certificate re-checked in exact arithmetic for the {check.representation} gains this file runs\n"
            f" * (Kp = {check.kp!r} 1/s, Ki = {check.ki!r} 1/s^2): {verdict}. */\n")


def quantised_result(check) -> dict | None:
    """The ``quantised_check`` entry of export-c's --json result (None: nothing to re-check)."""
    if check is None:
        return None
    if isinstance(check, NotRechecked):
        return {"rechecked": False, "reason": check.reason}
    return {"rechecked": True, "representation": check.representation, "kp": check.kp, "ki": check.ki,
            "valid": check.report.valid, "checks": len(check.report.lines)}
