"""Standalone verifier: ``python -m robust_pi.certificate CERT [--json]``.

The same exact check as ``robust-pi check`` (exit 0 valid and the claim meets its stated goal,
1 not proven or weaker than its goal, 2 malformed; the first line is the verdict), but without
building the whole CLI, whose other verbs import solvers: this process imports no solver at all
(docs/certificates.md §check).
"""

from __future__ import annotations

import argparse
import sys

from robust_pi.certificate.check.certificate import check_certificate
from robust_pi.errors import BadInputError
from robust_pi.io.atomic import dumps_json
from robust_pi.io.jsonio import load_json


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m robust_pi.certificate", description=__doc__.splitlines()[0])
    parser.add_argument("cert", help="robust-pi/certificate@1 JSON file")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    args = parser.parse_args(argv)
    try:
        report = check_certificate(load_json(args.cert), args.cert)
    except BadInputError as exc:
        print(f"robust_pi.certificate: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        print(dumps_json({"schema": "robust-pi/check-result@1", "certificate": args.cert, "valid": report.valid,
                          "goal": report.goal, "goal_met": report.goal_met, "verdict": report.verdict(),
                          "claim": list(report.claim), "checks": list(report.lines),
                          "failures": list(report.failures)}), end="")
    else:
        print("\n".join([report.verdict(), "", *report.claim, "", *report.lines]))
    return 0 if report.passed else 1


if __name__ == "__main__":
    sys.exit(main())
