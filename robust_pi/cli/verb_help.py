"""What every verb's ``--help`` ends with: the files it writes, its default folder, its exit codes.

One table (``VERB_HELP``) and one renderer (``epilog``) so that every verb states the same things
in the same words (docs/cli.md). The exit codes follow the contract: 0 done, 1 a negative verdict,
2 bad input or usage (the message names the file and the key), 3 a numerical failure the tool
could not recover from (the message names the step); each verb says what 0 and 1 mean for it.

Each verb's default output folder is its own (``DEFAULT_OUT``), so a run of one verb with its
defaults never overwrites the results of another.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

#: Default ``--out`` folder of each verb that writes a folder (distinct: no default run overwrites
#: another verb's results).
DEFAULT_OUT = {
    "tune": Path("robust-pi-tune"),
    "certify": Path("robust-pi-certify"),
    "simulate": Path("robust-pi-simulate"),
    "compare": Path("robust-pi-compare"),
    "export-c": Path("robust-pi-firmware"),
    "identify": Path("robust-pi-identify"),
}

BAD_INPUT = "bad input or usage (the message names the file and the key); nothing is written"
NUMERICAL = "a numerical failure the tool could not recover from (the message names the step); nothing is written"


@dataclass(frozen=True)
class VerbHelp:
    """The files a verb writes and what each exit code means for it."""

    files: tuple[str, ...]
    exit_codes: tuple[tuple[int, str], ...]
    note: str = ""


def _codes(done: str, negative: str, bad: str = BAD_INPUT, numerical: str = NUMERICAL) -> tuple[tuple[int, str], ...]:
    return ((0, done), (1, negative), (2, bad), (3, numerical))


VERB_HELP = {
    "tune": VerbHelp(
        files=("DIR/gains.json (robust-pi/gains@1)", "DIR/gains.csv", "DIR/certificate.json (when a level is certified)",
               "DIR/report.md", "DIR/plots/*.png"),
        exit_codes=_codes("the robust-performance goal is certified",
                          "the goal was not met; everything is still written and the report says by how much"),
        note="With a full-order formulation (controller.structure = \"full-order\", e.g. "
             "formulations/full-order-dk-v1.toml): DIR/controller.json (robust-pi/controller@1), "
             "DIR/comparison.json (robust-pi/comparison@1), DIR/certificate.json (when the full-order loop is "
             "certified), DIR/report.md, DIR/plots/mu.png and comparison.png; the same exit codes, about the "
             "full-order loop. With a schedule (kind = \"scheduled\"): DIR/schedule-certificate.json, "
             "DIR/certificates/node-I-J.json, and DIR/.tune-checkpoint/ while it runs (each finished node gain "
             "pair, for resuming; removed at the end); --workers N / --scheduler ADDRESS run the node pairs as "
             "independent jobs."),
    "certify": VerbHelp(
        files=("DIR/certificate.json (robust-pi/certificate@1) of the level certified, goal met or not",),
        exit_codes=_codes("the formulation's goal is certified",
                          "not certified (the certificate of the weaker level is still written), or the gains are "
                          "nominally unstable or destabilise the uncertainty set (nothing written)",
                          numerical="every level tried failed numerically (no verdict on the gains); nothing is written"),
        note="--out names a folder, as on every verb. A path ending in .json is still accepted as the certificate "
             "file itself (deprecated; a note on standard error says so, except with --quiet)."),
    "check": VerbHelp(
        files=("none: the verdict, the claim and every inequality go to standard output",),
        exit_codes=_codes("every inequality is proven and the claim meets its stated goal",
                          "an inequality is not proven, or the proof is valid but the claim is weaker than its goal "
                          "(the first line says which)",
                          bad="malformed certificate or unreadable file (the message names the file and the key)",
                          numerical="not expected: the check is exact rational arithmetic, without a solver")),
    "mu": VerbHelp(
        files=("RESULT (robust-pi/mu-result@1), only with --out RESULT: a file, not a folder",),
        exit_codes=_codes("the bounds are computed",
                          "for a system: some frequency interval is unproven, and no peak upper bound is reported")),
    "hinfstruct": VerbHelp(
        files=("RESULT (robust-pi/hinfstruct-result@1), only with --out RESULT: a file, not a folder",),
        exit_codes=_codes("a stabilising controller of the structure was found",
                          "no stabilising controller of that structure was found (RESULT still written, with the best "
                          "spectral abscissa)")),
    "simulate": VerbHelp(
        files=("DIR/metrics.json (robust-pi/metrics@1)", "DIR/traces.csv", "DIR/plots/heading.png",
               "DIR/runs.csv (with --runs > 1)",
               "DIR/.simulate-checkpoint/ while a job of --runs > 1 runs (finished chunks, for resuming; removed "
               "at the end)"),
        exit_codes=_codes("every run is stable and settles without sustained oscillation",
                          "a run was flagged unstable or oscillating; everything is still written")),
    "compare": VerbHelp(
        files=("DIR/metrics.json (robust-pi/comparison@1)", "DIR/report.md", "DIR/plots/heading.png"),
        exit_codes=_codes("every run of every compared controller is stable",
                          "a run of a compared controller was flagged unstable or oscillating; everything is still "
                          "written")),
    "export-c": VerbHelp(
        files=("DIR/robust_pi_heading.h", "DIR/robust_pi_heading.c"),
        exit_codes=_codes("both files are written", "not used")),
    "identify": VerbHelp(
        files=("DIR/plant.json (robust-pi/heading-model@1)", "DIR/report.md"),
        exit_codes=_codes("the model is fitted", "not used: a log that leaves the linear regime is still "
                          "fitted, and the report and standard error say so")),
}


def epilog(verb: str) -> str | None:
    """The ``--help`` epilog of ``verb``: files written (with the default folder), exit codes, a note.

    Paragraphs are separated by blank lines and lines by single newlines; no square brackets
    (the help is rendered as rich markup)."""
    info = VERB_HELP.get(verb)
    if info is None:
        return None
    files = "Writes:\n" + "\n".join(f"  {name}" for name in info.files)
    if verb in DEFAULT_OUT:
        files += (f"\nDIR is --out, default ./{DEFAULT_OUT[verb]} (each verb has its own default folder). Only these "
                  f"files are written, each atomically; other files in DIR are left as they are and listed on "
                  f"standard error, with the outputs of other verbs it holds.")
    codes = "Exit codes:\n" + "\n".join(f"  {code}  {text}" for code, text in info.exit_codes)
    return "\n\n".join(part for part in (files, codes, info.note) if part)
