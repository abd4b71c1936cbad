"""The generated C cross-compiled for the study's MCU class and run on an emulated Cortex-M3.

``arm-none-eabi-gcc -mcpu=cortex-m3 -mthumb`` (newlib, --specs=rdimon.specs: printf and exit by
semihosting) builds the same sources and a harness with a recorded sequence compiled in;
``qemu-system-arm -M mps2-an385 -semihosting`` (ARM's AN385 image, a Cortex-M3) runs it. The outputs
must equal the host build's: Q16.16 bit for bit; float (soft-float on the M3, no FPU) also bit for
bit, the tolerance theory gives for two IEEE round-to-nearest implementations of the same operation
sequence. The code size of the controller object
(arm-none-eabi-size, -Os and -O2) is printed. Without the tools the tests skip and say so;
``tests/setup-toolchains.sh`` installs them (Debian packages gcc-arm-none-eabi,
libnewlib-arm-none-eabi, qemu-system-arm).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from helpers_export import CFLAGS, compiler, heading_sequence, write_gains, wrap_sequence
from helpers_schedule import embedded_harness, float_bits, schedule_doc, schedule_sequence, write_doc
from robust_pi.cli.main import run
from robust_pi.export.c_float import c_float_literal, float32

HERE = Path(__file__).resolve().parent / "cortex_m3"
ARM_CC, QEMU, ARM_SIZE = "arm-none-eabi-gcc", "qemu-system-arm", "arm-none-eabi-size"
ARM_FLAGS = ["-mcpu=cortex-m3", "-mthumb", "-std=c99", "-Wall", "-Wextra", "-Werror", "-ffp-contract=off"]


def _tools() -> None:
    missing = [t for t in (ARM_CC, QEMU, ARM_SIZE) if shutil.which(t) is None]
    if missing:
        pytest.skip(f"{', '.join(missing)} not on PATH: the Cortex-M3 build cannot run here "
                    "(install with tests/setup-toolchains.sh)")
    probe = subprocess.run([ARM_CC, "-print-file-name=rdimon.specs"], capture_output=True, text=True)
    if not Path(probe.stdout.strip()).is_file():
        pytest.skip("newlib's rdimon.specs not found (Debian package libnewlib-arm-none-eabi)")


def _export(where: Path, gains: Path, *fixed) -> Path:
    out = where / "fw"
    assert run(["export-c", str(gains), "--out", str(out), "--quiet", *fixed]) == 0
    return out


def _inputs(yaw, sp, fixed: bool) -> list[tuple[str, str]]:
    if fixed:
        return [(f"INT32_C({int(round(a * 65536))})", f"INT32_C({int(round(b * 65536))})") for a, b in zip(yaw, sp)]
    return [(c_float_literal(float32(a)), c_float_literal(float32(b))) for a, b in zip(yaw, sp)]


def _host(out: Path) -> list[str]:
    binary = out / "host"
    subprocess.run([compiler(), *CFLAGS, "-I", str(out), str(out / "harness.c"), str(out / "robust_pi_heading.c"),
                    "-o", str(binary)], check=True, capture_output=True, text=True, timeout=120)
    return subprocess.run([str(binary)], check=True, capture_output=True, text=True, timeout=60).stdout.split()


def _cortex_m3(out: Path) -> list[str]:
    elf = out / "m3.elf"
    subprocess.run([ARM_CC, *ARM_FLAGS, "-O2", "--specs=rdimon.specs", "-T", str(HERE / "m3.ld"), "-I", str(out),
                    str(HERE / "vectors.c"), str(out / "harness.c"), str(out / "robust_pi_heading.c"), "-o", str(elf)],
                   check=True, capture_output=True, text=True, timeout=120)
    done = subprocess.run([QEMU, "-M", "mps2-an385", "-nographic", "-semihosting", "-monitor", "none", "-serial", "none",
                           "-kernel", str(elf)], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return done.stdout.split()


def _size(out: Path) -> dict[str, tuple[int, int, int]]:
    sizes = {}
    for opt in ("-Os", "-O2"):
        obj = out / f"heading{opt}.o"
        subprocess.run([ARM_CC, *ARM_FLAGS, opt, "-c", str(out / "robust_pi_heading.c"), "-o", str(obj)], check=True,
                       capture_output=True, text=True, timeout=120)
        row = subprocess.run([ARM_SIZE, str(obj)], check=True, capture_output=True, text=True).stdout.splitlines()[1]
        text, data, bss = (int(x) for x in row.split()[:3])
        sizes[opt] = (text, data, bss)
    nm = shutil.which("arm-none-eabi-nm")
    helpers = subprocess.run([nm, "-u", str(out / "heading-Os.o")], capture_output=True, text=True).stdout.split() if nm else []
    sizes["libgcc helpers (not counted)"] = tuple(h for h in helpers if h != "U")
    return sizes


CASES = {
    "fixed-gains": lambda d: write_gains(d),
    "schedule": lambda d: write_doc(d, schedule_doc()),
}


@pytest.mark.parametrize("kind", sorted(CASES))
@pytest.mark.parametrize("fixed", [False, True], ids=["float", "q16"])
def test_cortex_m3_build_equals_the_host_build(tmp_path, kind, fixed):
    _tools()
    gains = CASES[kind](tmp_path)
    out = _export(tmp_path, gains, *(("--fixed-point",) if fixed else ()))
    if kind == "schedule":
        yaw, sp = (np.concatenate(p) for p in zip(schedule_sequence(51, n=800), schedule_sequence(52, n=800, around_pi=True)))
    else:
        yaw, sp = (np.concatenate(p) for p in zip(heading_sequence(51, n=800), wrap_sequence(52, n=800)))
    (out / "harness.c").write_text(embedded_harness(_inputs(yaw, sp, fixed), fixed_point=fixed))
    host, m3 = _host(out), _cortex_m3(out)
    assert len(host) == len(m3) == len(yaw)
    sizes = _size(out)
    print(f"{kind} {'q16' if fixed else 'float'}: arm-none-eabi-size of robust_pi_heading.o (text, data, bss) "
          + ", ".join(f"{opt} {s}" for opt, s in sizes.items()))
    assert all(0 < sizes[opt][0] < 4096 for opt in ("-Os", "-O2"))     # fits a small MCU's flash budget
    if fixed:
        assert sizes["libgcc helpers (not counted)"] == ()    # integer only: no run-time helper at all
    if not fixed:
        h, m = float_bits(host), float_bits(m3)
        print(f"float: max |host - Cortex-M3| = {np.max(np.abs(h - m)):.3g} rad/s")
    # Q16.16: integer arithmetic, bit for bit. Float: the tolerance from theory is zero, since both sides
    # round every operation to nearest single precision in the same order (-ffp-contract=off, FLT_EVAL_METHOD 0;
    # the M3 by libgcc's IEEE soft-float), so equality of the bits is asserted.
    assert m3 == host
