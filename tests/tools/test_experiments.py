"""E1 from the command line, and the notebooks that reproduce the experiments."""

import json
from pathlib import Path

import pytest

from soccer.tools.cli import main

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_experiment_motion_meets_table_2_and_beats_it(tmp_path, capsys):
    assert main(["experiment", "motion", "--json", "--plots", str(tmp_path)]) == 0
    r = json.loads(capsys.readouterr().out)
    assert r["agent"]["mean"] <= 0.002
    assert r["ball_xy"]["mean"] <= 0.005
    assert r["ball_z_bounce"]["mean"] <= 0.05
    assert r["ball_z_bounce"]["mean"] < r["ball_z"]["mean"] / 5  # a small fraction of the no-bounce model's
    assert r["agent"]["paper_mean"] == 0.001913 and r["ball_z"]["paper_mean"] == 0.418519
    # the event-driven world is the model in free flight: rounding only
    assert r["event_driven"]["agent"] < 1e-9 and r["event_driven"]["ball_xy"] < 1e-9
    assert r["event_driven"]["ball_z_bounce"] <= 0.05
    assert r["goto"]["final_error"] < 0.05 and r["goto"]["max_overshoot"] <= 0.02
    assert r["dribble"]["min_gap"] > r["dribble"]["contact_gap"] and r["dribble"]["max_agent_slowdown_per_step"] == 0
    for f in r["figures"]:
        assert Path(f).stat().st_size > 10_000


def run_notebook(name: str, tmp_path) -> tuple[str, list]:
    """Execute a notebook (stored without outputs) in tmp_path; its printed text and its images."""
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.read(ROOT / "notebooks" / name, as_version=4)
    assert all(not c.get("outputs") for c in nb.cells if c.cell_type == "code"), "stored with outputs"
    nbclient.NotebookClient(
        nb, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    ).execute()
    outputs = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs]
    return "".join(o.get("text", "") for o in outputs), [o for o in outputs if "image/png" in o.get("data", {})]


@pytest.mark.slow
def test_motion_notebook_runs(tmp_path):
    text, images = run_notebook("motion_models.ipynb", tmp_path)
    assert "Table 2" in text and "F_dmax" in text
    assert len(images) >= 2


@pytest.mark.slow
def test_localization_notebook_runs(tmp_path, monkeypatch):
    monkeypatch.setenv(
        "E2_SEEDS", "1"
    )  # a small setting; the default is the 5 seeds of the table in docs/localization.md
    text, images = run_notebook("localization.ipynb", tmp_path)
    assert "seeds [0]" in text
    assert "Table 3" in text and "kfsf" in text
    assert len(images) == 1


@pytest.mark.slow
def test_pass_evaluation_notebook_runs(tmp_path, monkeypatch):
    monkeypatch.setenv("E3_TRAIN", "20")  # a small setting; the defaults are the paper's
    monkeypatch.setenv("E3_TEST", "6")
    text, images = run_notebook("pass_evaluation.ipynb", tmp_path)
    assert "20 training episodes" in text and "Table 5" in text and "of 6 test episodes" in text
    assert "Fuzzy Naive Bayes {10: " in text and "Gaussian Naive Bayes {10: " in text
    assert "match examples" in text and "fnb on matches {30: " in text and "gnb on E3 {20: " in text
    assert len(images) == 3
