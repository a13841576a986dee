"""The portable mode: numpy, glibc and OpenBLAS held to code every x86-64 CPU runs, so that the
same seed gives the same game whatever the CPU; and versions on record."""

import hashlib
import json
import os
import platform
import subprocess
import sys

import pyarrow.parquet as pq
import pytest

from soccer import portable
from soccer.provenance import LIBRARIES, describe, differences, provenance

X86 = platform.machine() in ("x86_64", "AMD64")
# what another x86-64 CPU looks like to these libraries: numpy limited to AVX2 (no AVX-512 targets) and
# OpenBLAS on its Haswell kernel, as on an AVX2-only CPU (the AMD EPYC of issue 20)
AVX2_CPU = {"NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR", "OPENBLAS_CORETYPE": "Haswell"}


def run(args, env=None, cwd=None) -> subprocess.CompletedProcess:
    base = {k: v for k, v in os.environ.items() if k not in ("SOCCER3D_PORTABLE", *portable.environment({}))}
    return subprocess.run(
        [sys.executable, *args],
        env={**base, **(env or {})},
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )


CPU_REPORT = "import json; from soccer import portable; print(json.dumps(portable.cpu()))"


def test_the_portable_environment_holds_numpy_blas_and_libm():
    env = portable.environment({"GLIBC_TUNABLES": "glibc.malloc.check=0", "NPY_ENABLE_CPU_FEATURES": "AVX2"})
    from numpy._core._multiarray_umath import __cpu_dispatch__

    assert env["NPY_DISABLE_CPU_FEATURES"].split() == list(__cpu_dispatch__)
    assert "NPY_ENABLE_CPU_FEATURES" not in env and env["OPENBLAS_NUM_THREADS"] == "1"
    if X86:
        assert env["OPENBLAS_CORETYPE"] == "Nehalem"
        # a tunable of the user's is kept beside the mode's
        assert env["GLIBC_TUNABLES"] == "glibc.malloc.check=0:" + portable.GLIBC_HWCAPS


def test_a_process_started_in_the_mode_reports_it_and_a_plain_one_does_not():
    inside = run(["-m", "soccer.portable", sys.executable, "-c", CPU_REPORT])
    assert inside.returncode == 0, inside.stderr
    c = json.loads(inside.stdout)
    assert c["portable"] is True and c["numpy_dispatched"] == []
    plain = json.loads(run(["-c", CPU_REPORT]).stdout)
    assert plain["portable"] is False
    # a variable set inside a running process is not the mode: glibc read its tunables at the start
    late = run(["-c", "import os; os.environ['SOCCER3D_PORTABLE'] = '1'; " + CPU_REPORT])
    assert json.loads(late.stdout)["portable"] is False


def test_the_launcher_refuses_what_it_cannot_run():
    r = run(["-m", "soccer.portable", "no-such-program-here"])
    assert r.returncode == 2 and "cannot run 'no-such-program-here'" in r.stderr and "Traceback" not in r.stderr
    assert run(["-m", "soccer.portable"]).returncode == 2


def _game(tmp_path, name, mode, env=None) -> str:
    """A SHA-256 of every body's state at every step of a short seeded game (2 v 2, 2 x 2 s), played by `soccer`."""
    log = tmp_path / f"{name}.parquet"
    r = run(
        ["-m", "soccer", mode, "match", "--players", "2", "--half", "2", "--seed", "3", "--quiet", "--log", str(log)],
        env=env,
        cwd=tmp_path,
    )
    assert r.returncode == 0, r.stderr
    table = pq.read_table(log)
    return hashlib.sha256(
        b"".join(table.column(c).to_numpy().tobytes() for c in ("x", "y", "z", "vx", "vy", "vz"))
    ).hexdigest()


@pytest.mark.slow
@pytest.mark.skipif(not X86, reason="the portable mode's promise is made for x86-64")
def test_another_cpu_plays_the_same_game_in_the_portable_mode(tmp_path):
    """In the portable mode (the default of `soccer`) a CPU that offers less plays the same game bit for
    bit. (Natively, what the CPU offers changes the last bits of numpy's and libm's results; since the
    agents and the game exchange numbers at the text's precision, those differences rarely reach the game:
    docs/reproducibility.md.)"""
    here, avx2 = _game(tmp_path, "p", "--portable"), _game(tmp_path, "p2", "--portable", AVX2_CPU)
    assert here == avx2


def test_versions_on_record():
    p = provenance()
    assert set(p) == {"soccer3d", "python", *LIBRARIES, "cpu"}
    assert p["mujoco"] == __import__("mujoco").__version__ and p["numpy"] == __import__("numpy").__version__
    assert differences(p, p) == [] and differences(None, p) == []
    old = {**p, "mujoco": "0.0.1", "cpu": {**p["cpu"], "portable": not p["cpu"]["portable"]}}
    was, now = ("on" if x else "off" for x in (old["cpu"]["portable"], p["cpu"]["portable"]))
    assert differences(old, p) == [f"mujoco 0.0.1 (installed: {p['mujoco']})", f"portable mode {was} (now: {now})"]
    assert f"mujoco {p['mujoco']}" in describe(p)


def test_soccer_version_names_the_libraries_and_the_mode():
    r = run(["-m", "soccer", "--version"])
    assert r.returncode == 0, r.stderr
    p = provenance()
    lines = r.stdout.splitlines()
    assert lines[0] == f"soccer3d {p['soccer3d']}"
    for dist in LIBRARIES:
        assert f"{dist} {p[dist]}" in lines
    assert lines[-1].startswith("cpu ") and "portable mode" in lines[-1]
    native = run(["-m", "soccer", "--native", "--version"]).stdout.splitlines()[-1]
    assert "native" in native
