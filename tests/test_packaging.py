"""A wheel carries the MJCF models as real files, and an installed copy builds a game from them."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_an_installed_wheel_carries_the_models_and_builds_a_game(tmp_path):
    assert not (ROOT / "soccer" / "models").is_symlink()  # no link in the tree (Windows checkouts)
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps", "-w", str(tmp_path), str(ROOT)],
                   check=True, capture_output=True)
    wheel = next(tmp_path.glob("soccer3d-*.whl"))
    names = zipfile.ZipFile(wheel).namelist()
    assert {"soccer/models/pitch.xml", "soccer/models/player.xml", "soccer/models/ball.xml"} <= set(names)
    site = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--target", str(site), str(wheel)],
                   check=True, capture_output=True)
    code = ("import soccer, sys; from soccer.sim.game import Game; g = Game(); g.reset(); "
            "print(soccer.__file__); print(g.n_agents)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, check=True,
                         env={**os.environ, "PYTHONPATH": str(site)})
    where, agents = out.stdout.split()
    assert where.startswith(str(site)) and agents == "22"
