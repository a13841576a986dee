"""The examples: what a user without their extra gets."""

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLE = Path(__file__).parents[1] / "examples" / "train_striker.py"


@pytest.mark.slow  # a fresh interpreter, which imports jax where it is installed
def test_the_learning_example_without_its_extra_says_how_to_install_it():
    """skrl hidden (where the train extra is not installed, flax or jax is missing first): one line naming the
    extra, no traceback."""
    run = subprocess.run(
        [
            sys.executable,
            "-c",
            "import runpy, sys; sys.modules['skrl'] = None; sys.argv = ['train_striker.py']; "
            f"runpy.run_path({str(EXAMPLE)!r}, run_name='__main__')",
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert run.returncode == 1
    assert "needs the train extra (" in run.stderr and "is missing): make striker" in run.stderr
    assert "Traceback" not in run.stderr
