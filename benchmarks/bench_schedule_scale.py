"""A 5 x 5 gain schedule tuned and certified on 1 and on 2 worker processes: both wall-clock times and their ratio.

Run: ``python benchmarks/bench_schedule_scale.py [--workers 1 2] [--keep DIR]``.

The schedule is formulations/scheduled-pi-v1.toml with a 5 x 5 node table (|e_y| breakpoints 0, 0.01, 0.04,
0.1, 0.3 rad; |Δe_y| breakpoints 0, 0.004, 0.008, 0.012, 0.015 rad per period) whose 25 nodes are 25
distinct gain pairs, so every node is its own job: the shipped table's regimes (the small-error robust PI,
more proportional gain in the launch band, integral action at large errors), each node's Kp lowered by 2.5 %
per |Δe_y| column and Ki raised by 5 % per column. Each run is ``robust-pi tune`` in a fresh process on a
fresh output folder (identification loaded from the package's shipped plant, as for the default scenario),
with ``--workers N``: the wall-clock time of the whole verb (start-up, then on N processes the sectors with
the short nonlinear validation, the hull LMI and the node certificates, then the writes). The outputs of the runs are compared byte for byte
(they must be identical) and the number of proven nodes is printed, with each run's CPU seconds (the
process and its workers) and the 1-minute load average: on a machine shared with other work the wall
times, and so their ratio, depend on what else runs. So each process's own CPU seconds are printed too
(read from /proc/PID/stat, sampled every ``SAMPLE`` s, so each may miss up to that much at the process's
end; Linux only): the main process's and each worker's. The busiest process's CPU time bounds from below
what the run can take on free cores; what each needs does not depend on the load.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import threading
import time
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
BASE = REPO / "formulations" / "scheduled-pi-v1.toml"
E_BREAKPOINTS = (0.0, 0.01, 0.04, 0.1, 0.3)
DE_BREAKPOINTS = (0.0, 0.004, 0.008, 0.012, 0.015)
ROW_KP = (22.64, 22.0, 60.0, 24.0, 20.0)
ROW_KI = (10.0, 9.0, 10.0, 11.0, 250.0)


def table() -> tuple[list[list[float]], list[list[float]]]:
    """(kp, ki) of the 5 x 5 table (module docstring), rounded to 4 significant digits."""
    kp = [[float(f"{k * (1 - 0.025 * j):.4g}") for j in range(5)] for k in ROW_KP]
    ki = [[float(f"{k * (1 + 0.05 * j):.4g}") for j in range(5)] for k in ROW_KI]
    return kp, ki


def distinct() -> int:
    kp, ki = table()
    return len({(a, b) for row_p, row_i in zip(kp, ki) for a, b in zip(row_p, row_i)})


def formulation_text() -> str:
    """The benchmark's formulation: the shipped schedule's with the 5 x 5 table in [schedule]."""
    lines, kp, ki = BASE.read_text().splitlines(), *table()
    start = lines.index("[schedule]")
    end = next(i for i in range(start + 1, len(lines)) if lines[i].startswith("["))
    schedule = ["[schedule]", f"e_breakpoints = {list(E_BREAKPOINTS)}", f"de_breakpoints = {list(DE_BREAKPOINTS)}",
                f"kp = {kp}", f"ki = {ki}", f"sector_frequency = {tomllib.loads(BASE.read_text())['schedule']['sector_frequency']}", ""]
    text = "\n".join(lines[:start] + schedule + lines[end:]) + "\n"
    return text.replace('name = "scheduled-pi-v1"', 'name = "scheduled-pi-5x5-bench"')


SAMPLE = 0.1       #: s between two readings of the processes' CPU times


def _stat(pid: int) -> tuple[int, float] | None:
    """(parent pid, own user + system CPU seconds) of a process from /proc/PID/stat (proc(5)), None if gone."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2:].split()          # after "pid (comm) ": state, ppid, ...
    return int(fields[1]), (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


class TreeCpu(threading.Thread):
    """Samples the own CPU seconds of a process and of its descendants until ``stop`` is set."""

    def __init__(self, root: int):
        super().__init__(daemon=True)
        self.root, self.cpu, self.stop = root, {}, threading.Event()

    def run(self) -> None:
        while not self.stop.is_set():
            stats = {pid: _stat(pid) for pid in (int(n) for n in os.listdir("/proc") if n.isdigit())}
            tree = {self.root}
            for pid, st in sorted(stats.items()):
                if st is not None and st[0] in tree:
                    tree.add(pid)
            for pid in tree:
                if stats.get(pid) is not None:
                    self.cpu[pid] = max(self.cpu.get(pid, 0.0), stats[pid][1])
            self.stop.wait(SAMPLE)


def tune(formulation: Path, out: Path, workers: int) -> tuple[float, float, int, str, float, list[float]]:
    """(wall-clock seconds, CPU seconds of the process and its workers, exit code, last line on standard
    error, the main process's own CPU seconds, each other process's, largest first) of one ``robust-pi tune``."""
    env = dict(os.environ, PYTHONPATH=str(REPO))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    process = subprocess.Popen([sys.executable, "-m", "robust_pi.cli.main", "tune", "--formulation", str(formulation),
                                "--out", str(out), "--workers", str(workers)], env=env, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    sampler = TreeCpu(process.pid)
    sampler.start()
    _, stderr = process.communicate()
    seconds = time.perf_counter() - t0
    sampler.stop.set()
    sampler.join()
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if process.returncode not in (0, 1):
        raise SystemExit(f"tune --workers {workers} failed ({process.returncode}):\n{stderr}")
    others = sorted((c for pid, c in sampler.cpu.items() if pid != process.pid), reverse=True)
    return seconds, cpu, process.returncode, stderr.strip().splitlines()[-1], sampler.cpu.get(process.pid, 0.0), others


def files(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--keep", type=Path, default=None, help="Write the runs' folders here (default: a temporary folder).")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        root = args.keep or Path(tmp)
        root.mkdir(parents=True, exist_ok=True)
        formulation = root / "scheduled-pi-5x5-bench.toml"
        formulation.write_text(formulation_text())
        print(f"5 x 5 schedule, {distinct()} distinct gain pairs; "
              f"{os.cpu_count()} CPUs")
        times, outputs = {}, {}
        for n in args.workers:
            load = os.getloadavg()[0]
            seconds, cpu, code, verdict, main_cpu, others = tune(formulation, root / f"workers-{n}", n)
            times[n], outputs[n] = seconds, files(root / f"workers-{n}")
            print(f"  --workers {n}: {seconds:6.1f} s wall, {cpu:6.1f} s CPU (1-min load average {load:.1f} at the "
                  f"start, {os.getloadavg()[0]:.1f} at the end; exit {code}): {verdict}", flush=True)
            print(f"    own CPU seconds: main process {main_cpu:.1f}"
                  + (f", worker processes {', '.join(f'{c:.1f}' for c in others)}" if others else ""), flush=True)
        first = args.workers[0]
        same = all(outputs[n] == outputs[first] for n in args.workers)
        print(f"outputs identical across worker counts: {'yes' if same else 'NO'}")
        summary = json.loads(outputs[first]["schedule-certificate.json"])
        print(f"proven: {summary['summary']}")
        for n in args.workers[1:]:
            print(f"ratio time(--workers {first}) / time(--workers {n}) = {times[first] / times[n]:.2f}")
        if not same:
            raise SystemExit(1)


if __name__ == "__main__":
    main()
