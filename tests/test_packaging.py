"""A wheel carries the MJCF models and the shipped classifiers as real files, builds without a warning,
and an installed copy builds a game from them."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_an_installed_wheel_carries_the_models_and_builds_a_game(tmp_path):
    assert not (ROOT / "soccer" / "models").is_symlink()  # no link in the tree (Windows checkouts)
    # with the locked setuptools of this environment, not one fetched for an isolated build
    build = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "-v",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            str(tmp_path),
            str(ROOT),
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    assert "is absent from the `packages` configuration" not in build.stdout + build.stderr
    wheel = next(tmp_path.glob("soccer3d-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    assert {"soccer/models/pitch.xml", "soccer/models/player.xml", "soccer/models/ball.xml"} <= set(names)
    assert {f"soccer/agent/data/{m}.json" for m in ("fnb", "gnb", "fnb_learned")} <= set(names)
    assert {"soccer/server/server.py", "soccer/server/agent.py", "soccer/client.py"} <= set(names)
    site = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(site), str(wheel)],
        check=True,
        capture_output=True,
    )
    code = (
        "import soccer, sys; from soccer.sim.game import Game; g = Game(); g.reset(); "
        "print(soccer.__file__); print(g.n_agents)"
    )
    out = subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        check=True,
        env={**os.environ, "PYTHONPATH": str(site)},
    )
    where, agents = out.stdout.split()
    assert where.startswith(str(site)) and agents == "22"
