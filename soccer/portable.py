"""The portable mode: the same seed gives the same game, bit for bit, on every x86-64 CPU.

Three libraries pick their code by the CPU they run on, and each choice changes the last bits of
results that a game then amplifies:

- numpy dispatches its ufuncs (exp, log, sin, arctan2, ... in float32 and float64) to AVX2 or AVX-512
  code: held to its baseline (x86-64-v2) by ``NPY_DISABLE_CPU_FEATURES``, set to every dispatch target
  numpy names;
- glibc's libm, which numpy's baseline and MuJoCo call for float64 transcendentals, has FMA and AVX
  variants: held to its generic code by ``GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX,-AVX2,-FMA,-FMA4``;
- OpenBLAS (matrix products) picks a kernel per CPU and splits work over threads: pinned to its
  Nehalem kernel (x86-64-v2, like numpy's baseline) and one thread.

All three are read when a process starts (glibc) or when the library loads, so the mode is an
environment that a process is started in: ``python -m soccer.portable CMD ...`` runs CMD in it, and
``soccer --portable ...`` (the default of every ``soccer`` command) restarts itself in it. MuJoCo has no
CPU dispatch of its own. On other architectures the same variables hold numpy and OpenBLAS, but the
promise is made (and tested) for x86-64 only.
"""

from __future__ import annotations

import os
import platform
import sys

GLIBC_HWCAPS = "glibc.cpu.hwcaps=-AVX,-AVX2,-FMA,-FMA4"
OPENBLAS_KERNEL = "Nehalem"
_MARK = "SOCCER3D_PORTABLE"


def _dispatch_targets() -> list[str]:
    """The CPU targets numpy dispatches to beyond its baseline (numpy's own names)."""
    from numpy._core._multiarray_umath import __cpu_dispatch__

    return list(__cpu_dispatch__)


def environment(base: dict[str, str] | None = None) -> dict[str, str]:
    """`base` (default: this process's environment) with the portable mode's variables set."""
    env = dict(os.environ if base is None else base)
    env["NPY_DISABLE_CPU_FEATURES"] = " ".join(_dispatch_targets())
    env.pop("NPY_ENABLE_CPU_FEATURES", None)
    env["OPENBLAS_NUM_THREADS"] = "1"
    if platform.machine() in ("x86_64", "AMD64"):
        env["OPENBLAS_CORETYPE"] = OPENBLAS_KERNEL
        tunables = [t for t in env.get("GLIBC_TUNABLES", "").split(":") if t and not t.startswith("glibc.cpu.hwcaps=")]
        env["GLIBC_TUNABLES"] = ":".join(tunables + [GLIBC_HWCAPS])
    env[_MARK] = "1"
    return env


def started() -> bool:
    """Whether this process was started in the portable environment (by `execute` or a parent)."""
    return os.environ.get(_MARK) == "1"


def active() -> bool:
    """Whether this process runs in the portable mode: started in its environment, with numpy's
    dispatch held to the baseline."""
    if not started():
        return False
    expected = environment()
    keys = ("NPY_DISABLE_CPU_FEATURES", "OPENBLAS_NUM_THREADS", "OPENBLAS_CORETYPE", "GLIBC_TUNABLES")
    if any(os.environ.get(k) != expected.get(k) for k in keys):
        return False
    from numpy._core._multiarray_umath import __cpu_features__

    return not any(__cpu_features__.get(t, False) for t in _dispatch_targets())


def cpu() -> dict:
    """What this process computes with: the machine, numpy's baseline and the targets it dispatches to
    here, OpenBLAS's kernel, and whether the portable mode holds them."""
    from numpy._core._multiarray_umath import __cpu_baseline__, __cpu_features__

    return {
        "machine": platform.machine(),
        "portable": active(),
        "numpy_baseline": list(__cpu_baseline__),
        "numpy_dispatched": [t for t in _dispatch_targets() if __cpu_features__.get(t, False)],
        "openblas_kernel": os.environ.get("OPENBLAS_CORETYPE", "detected"),
        "glibc_hwcaps": os.environ.get("GLIBC_TUNABLES", "") or "detected",
    }


def execute(argv: list[str]) -> None:
    """Replace this process by `argv` (a program and its arguments) in the portable environment."""
    os.execvpe(argv[0], argv, environment())


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: python -m soccer.portable PROGRAM [ARGS ...]\n\n" + __doc__.strip().splitlines()[0])
        return 0 if argv else 2
    try:
        execute(argv)
    except OSError as e:
        print(f"soccer.portable: cannot run {argv[0]!r}: {e.strerror}", file=sys.stderr)
        return 2
    return 0  # not reached


if __name__ == "__main__":
    sys.exit(main())
