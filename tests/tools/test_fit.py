"""The coefficient refit: known coefficients from a synthetic log, the paper's from the world's
noise-free scenarios, and clear refusals."""

import dataclasses
import json
import math

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from scipy.stats import binom

from soccer.agent.motion import MotionModel
from soccer.protocol.constants import Coefficients
from soccer.sim.config import GameConfig
from soccer.tools import scenarios
from soccer.tools.cli import main
from soccer.tools.fit import fit_logs
from soccer.tools.trajectory import COLUMNS, TrajectoryWriter

TRUE = Coefficients(F_dmax=250.0, xi_A=150.0, F_kmax=40.0, xi_B=0.3)


def synthetic_log(path, rng, dt=0.01, meta_dt=None, xi_jitter=0.0):
    """An agent under piecewise-constant drives (most at full power, some at 60 %, a teleport in
    between) and a ball kicked twice (full and half power) by a kicker standing behind it, from the
    analytic models. With `xi_jitter`, each drive's segment has its own agent drag, drawn with this
    relative standard deviation about the true one (what a segment's steps share)."""
    model = MotionModel(ball_mass=0.42, coefficients=TRUE, agent_mass=80.0, step=dt, cycle=20 * dt)
    n = 1200
    t = np.arange(n) * dt
    agent = np.zeros((n, 2, 2))  # position, velocity
    p, v = np.zeros(2), np.zeros(2)
    for c in range(n // 20):
        if xi_jitter:
            jittered = dataclasses.replace(TRUE, xi_A=TRUE.xi_A * (1 + xi_jitter * rng.standard_normal()))
            model = MotionModel(ball_mass=0.42, coefficients=jittered, agent_mass=80.0, step=dt, cycle=20 * dt)
        D = 100.0 if rng.random() < 0.7 else 60.0
        ang = rng.uniform(-np.pi, np.pi)
        F = model.drive_force(D) * np.array([np.cos(ang), np.sin(ang)])
        s = np.arange(20) * dt
        agent[c * 20 : (c + 1) * 20, 0] = model.agent_position(s, p, v, F)
        agent[c * 20 : (c + 1) * 20, 1] = model.agent_velocity(s, v, F)
        p, v = model.agent_position(20 * dt, p, v, F), model.agent_velocity(20 * dt, v, F)
        if c == 30:
            p, v = p + np.array([5.0, -3.0]), np.zeros(2)  # teleported by the referee
    ball = np.zeros((n, 2, 2))
    pb, vb = np.zeros(2), np.zeros(2)
    kicks = {50: (100.0, 0.3), 600: (50.0, 2.0)}
    k0, Fk = 0, np.zeros(2)
    for k in range(n):
        if k in kicks:
            K, ang = kicks[k]
            pb, vb = model.ball_state((k - k0) * dt, pb, vb, Fk, gravity=False)
            k0, Fk = k, model.kick_force(K) * np.array([np.cos(ang), np.sin(ang)])
        ball[k] = model.ball_state((k - k0) * dt, pb, vb, Fk, gravity=False)
    ball[:, 0] += [30.0, 20.0]  # away from the driving agent, which would be a second player in reach
    kicker = np.tile([0.0, -30.0], (n, 1))  # far away, but for the kicks
    for k, (_, ang) in kicks.items():
        kicker[k] = ball[k, 0] - math.sqrt(0.35**2 - 0.109**2) * np.array([np.cos(ang), np.sin(ang)])
    consts = {"agent_mass": 80.0, "ball_mass": 0.42, "seed": -1, "dt": dt if meta_dt is None else meta_dt}
    with TrajectoryWriter(path, ("ball", "left_1", "left_2"), consts) as log:
        for k in range(n):
            pos = np.array([[*ball[k, 0], 0.111], [*agent[k, 0], 0.22], [*kicker[k], 0.22]])
            vel = np.array([[*ball[k, 1], 0.0], [*agent[k, 1], 0.0], [0.0, 0.0, 0.0]])
            log(t[k : k + 1], pos[None], vel[None])
    return path


def test_fit_recovers_known_coefficients_from_a_synthetic_log(tmp_path):
    r = fit_logs([synthetic_log(tmp_path / "synthetic.parquet", np.random.default_rng(1))])
    for name in ("F_dmax", "xi_A", "F_kmax", "xi_B"):
        assert r[name] == pytest.approx(getattr(TRUE, name), rel=1e-6), name
        assert r[name + "_se"] >= 0
    assert r["segments"]["ball_kick"] == 2 and r["segments"]["ball_full_kick"] == 1
    assert r["residuals"]["agent"]["rms"] < 1e-6


def test_the_drags_standard_error_counts_what_each_segment_shares(tmp_path):
    """Every drive segment with its own drag (2 % about the true one): the residuals of a segment
    then share its error, and only a standard error clustered by segment covers the truth. Of 10
    logs, the +-1.96 SE interval of xi_A misses in fewer than the binomial's 5 % quantile allows."""
    hits = []
    for seed in range(10):
        r = fit_logs([synthetic_log(tmp_path / f"j{seed}.parquet", np.random.default_rng(seed), xi_jitter=0.02)])
        hits.append(abs(r["xi_A"] - TRUE.xi_A) <= 1.959963984540054 * r["xi_A_se"])
    assert sum(hits) >= binom.ppf(0.05, len(hits), 0.95), hits


def test_fit_of_the_noise_free_scenarios_is_within_1_percent_of_the_paper(tmp_path, capsys):
    cfg = GameConfig.draw(9)
    s = scenarios.sprint(tmp_path / "sprint.parquet", cfg)
    k = scenarios.kick(tmp_path / "kick.parquet", cfg)
    assert main(["fit", str(s), str(k), "--json"]) == 0
    r = json.loads(capsys.readouterr().out)
    paper = Coefficients()
    for name in ("F_dmax", "xi_A", "F_kmax", "xi_B"):
        assert r[name] == pytest.approx(getattr(paper, name), rel=0.01), name
        assert r[name + "_se"] is not None


def test_fit_refuses_bad_logs(tmp_path):
    # everything at rest: no segment to fit
    consts = {"agent_mass": 75.0, "ball_mass": 0.43, "dt": 0.01}
    with TrajectoryWriter(tmp_path / "rest.parquet", ("ball", "left_1"), consts) as log:
        for k in range(200):
            log([k * 0.01], np.array([[[0, 0, 0.111], [-1, 0, 0.22]]]), np.zeros((1, 2, 3)))
    with pytest.raises(ValueError, match="no usable segment"):
        fit_logs([tmp_path / "rest.parquet"])
    # no step in the metadata
    with TrajectoryWriter(tmp_path / "nodt.parquet", ("ball",), {"agent_mass": 75.0, "ball_mass": 0.43}) as log:
        for k in range(200):
            log([k * 0.01], np.zeros((1, 1, 3)), np.zeros((1, 1, 3)))
    with pytest.raises(ValueError, match="lacks 'dt'"):
        fit_logs([tmp_path / "nodt.parquet"])
    # too few rows
    with TrajectoryWriter(tmp_path / "short.parquet", ("ball",), {"agent_mass": 75.0, "ball_mass": 0.43}) as log:
        for k in range(5):
            log([k * 0.01], np.zeros((1, 1, 3)), np.zeros((1, 1, 3)))
    with pytest.raises(ValueError, match="rows; a fit needs at least"):
        fit_logs([tmp_path / "short.parquet"])
    # wrong columns
    cols = {c: [0.0] * 100 for c in COLUMNS if c not in ("vx", "object")}
    pq.write_table(pa.table(cols), tmp_path / "cols.parquet")
    with pytest.raises(ValueError, match="lacks the columns"):
        fit_logs([tmp_path / "cols.parquet"])
    with pytest.raises(ValueError, match="at least one"):
        fit_logs([])


def test_fit_command_reports_errors(tmp_path, capsys):
    assert main(["fit", str(tmp_path / "none.parquet")]) == 2
    assert "no such log file" in capsys.readouterr().err


@pytest.fixture(scope="module")
def chaser_logs(tmp_path_factory):
    """{seed: log} of one-minute 11 v 11 matches of the chasers with all noise on, seeds 1-4, as
    `soccer match --log` writes them."""
    folder = tmp_path_factory.mktemp("matches")
    logs = {}
    for seed in range(1, 5):
        logs[seed] = folder / f"m{seed}.parquet"
        args = ["match", "--half", "30", "--seed", seed, "--left", "chaser", "--right", "chaser", "--log", logs[seed]]
        assert main([*map(str, args), "--quiet"]) == 0
    return logs


@pytest.mark.slow
def test_fit_works_on_whole_noisy_matches(chaser_logs):
    """Scripted players drive mostly at full power and kick flat at full power; all noise is on.
    Drive noise (0.5 % per command) and kick power noise (0.4 %) average out over the segments. Two
    one-minute matches: in one of 22 chasers every kick may be touched again within its 0.1 s."""
    logs = [chaser_logs[seed] for seed in (1, 2)]
    r = fit_logs(logs)
    paper = Coefficients()
    assert r["segments"]["agent_full_drive"] > 100 and r["segments"]["ball_full_kick"] >= 1
    for name in ("F_dmax", "xi_A", "F_kmax", "xi_B"):
        assert r[name] == pytest.approx(getattr(paper, name), rel=0.01), name


@pytest.mark.parametrize("dt", [0.01, 0.02])
def test_the_logs_dt_is_read_and_used(tmp_path, dt):
    r = fit_logs([synthetic_log(tmp_path / "s.parquet", np.random.default_rng(2), dt=dt)])
    assert r["dt"] == dt
    for name in ("F_dmax", "xi_A", "F_kmax", "xi_B"):
        assert r[name] == pytest.approx(getattr(TRUE, name), rel=1e-6), name
    with pytest.raises(ValueError, match="dt 0.01 s disagrees with the time column's step 0.02 s"):
        fit_logs([synthetic_log(tmp_path / "bad.parquet", np.random.default_rng(2), dt=0.02, meta_dt=0.01)])


def covered(r, coefficients):
    """Whether each reported interval covers the coefficient (coefficients not fitted are left out)."""
    return {
        name: r[name + "_ci"][0] <= getattr(coefficients, name) <= r[name + "_ci"][1]
        for name in ("F_dmax", "xi_A", "F_kmax", "xi_B")
        if r[name] is not None
    }


@pytest.mark.parametrize("seed", [0, 9])
def test_intervals_cover_the_coefficients_on_noise_free_scenario_logs(tmp_path, seed):
    """The least-squares errors alone are 11-22 standard errors off here: the Euler-stepped world is
    not the analytic model, which the systematic half-width accounts for."""
    cfg = GameConfig.draw(seed)
    r = fit_logs([scenarios.sprint(tmp_path / "s.parquet", cfg), scenarios.kick(tmp_path / "k.parquet", cfg)])
    assert all(covered(r, Coefficients()).values()), r
    # the standard errors alone would not: the estimate is many of them off
    assert abs(r["F_dmax"] - Coefficients().F_dmax) > 5 * r["F_dmax_se"]
    assert r["F_dmax_systematic"] > 0 and r["xi_B_systematic"] > 0


@pytest.mark.slow
def test_intervals_cover_the_coefficients_on_noisy_matches(chaser_logs):
    """The intervals of 4 noisy matches (up to 16; F_kmax needs a clean kick): if each covered with
    exactly 0.95, fewer than the binomial's 5 % quantile would cover with probability under 5 %; the
    systematic half-widths make them wider."""
    hits = []
    for seed in range(1, 5):
        out = chaser_logs[seed]
        hits += covered(fit_logs([out]), Coefficients()).values()
    assert len(hits) >= 12
    assert sum(hits) >= binom.ppf(0.05, len(hits), 0.95), hits


# ---------------------------------------------------------------- logs fit did not write
@pytest.fixture(scope="module")
def scenario_logs(tmp_path_factory):
    folder = tmp_path_factory.mktemp("hostile")
    cfg = GameConfig.draw(4)
    return scenarios.sprint(folder / "sprint.parquet", cfg), scenarios.kick(folder / "kick.parquet", cfg)


def _rewrite(src, dst, meta=None, columns=None):
    """`src` written to `dst` with metadata constants changed (`meta`) and columns replaced (`columns`)."""
    table = pq.read_table(src)
    schema_meta = dict(table.schema.metadata)
    if meta is not None:
        consts = json.loads(schema_meta[b"soccer3d"])
        consts.update(meta)
        schema_meta[b"soccer3d"] = json.dumps(consts).encode()
    for name, values in (columns or {}).items():
        table = table.set_column(table.column_names.index(name), name, values)
    pq.write_table(table.replace_schema_metadata(schema_meta), dst)
    return dst


def _nan_like(table, name):
    return pa.array(np.full(table.num_rows, np.nan))


HOSTILE = [
    ("sprint", {"dt": None}, None, "metadata dt must be a number"),
    ("sprint", {"agent_mass": 0}, None, "metadata agent_mass must be in [20, 300] kg, got 0"),
    ("sprint", {"agent_mass": -75}, None, "metadata agent_mass must be in [20, 300] kg, got -75"),
    ("kick", {"ball_mass": 1e308}, None, "metadata ball_mass must be in [0.2, 2] kg, got 1e+308"),
    ("sprint", {"substeps": 2.5}, None, "metadata substeps must be an integer in [1, 1000]"),
    ("kick", {"noise_kick_power": float("nan")}, None, "metadata noise_kick_power must be finite"),
    (
        "sprint",
        None,
        {"object": lambda t: pa.array(np.zeros(t.num_rows, np.int64))},
        "column 'object' must hold body names (strings), got int64",
    ),
    (
        "sprint",
        None,
        {"t": lambda t: pa.array([str(v) for v in t.column("t").to_pylist()])},
        "column 't' must hold numbers (float64), got string",
    ),
    ("sprint", None, {"t": _nan_like}, "column 't' has a value that is not finite (nan) in row 0"),
    ("kick", None, {"t": _nan_like}, "column 't' has a value that is not finite (nan) in row 0"),
    (
        "kick",
        None,
        {"vx": lambda t: pa.array(np.where(np.arange(t.num_rows) == 7, np.inf, 0.0))},
        "column 'vx' has a value that is not finite (inf) in row 7",
    ),
    (
        "sprint",
        None,
        {"t": lambda t: pa.array(t.column("t").to_numpy() * 2)},
        "the metadata's dt 0.01 s disagrees with the time column's step 0.02 s",
    ),
    (
        "sprint",
        None,
        {"t": lambda t: pa.array(np.where(np.arange(t.num_rows) == 40, -1.0, t.column("t").to_numpy()))},
        "the times of ball must increase by the metadata's dt 0.01 s, but go from -1 to 0 s",
    ),
]


@pytest.mark.parametrize("which, meta, columns, message", HOSTILE)
def test_fit_refuses_a_hostile_log_naming_the_file_and_the_field(
    scenario_logs, tmp_path, capsys, which, meta, columns, message
):
    src = scenario_logs[0 if which == "sprint" else 1]
    table = pq.read_table(src)
    cols = {k: f(table, k) if f is _nan_like else f(table) for k, f in (columns or {}).items()}
    bad = _rewrite(src, tmp_path / "bad.parquet", meta, cols)
    assert main(["fit", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(bad) in err and message in err, err


def test_a_log_of_players_only_fits_what_it_holds(scenario_logs, tmp_path):
    table = pq.read_table(scenario_logs[0])
    players = table.filter(pa.compute.not_equal(table.column("object").cast(pa.string()), "ball"))
    pq.write_table(players, tmp_path / "players.parquet")
    r = fit_logs([tmp_path / "players.parquet"])
    paper = Coefficients()
    assert r["F_dmax"] == pytest.approx(paper.F_dmax, rel=0.01) and r["xi_A"] == pytest.approx(paper.xi_A, rel=0.01)
    assert r["F_kmax"] is None and r["xi_B"] is None
