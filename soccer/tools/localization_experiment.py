"""E2: localization (paper section 4.5, Tables 3 and 4).

An agent runs at full drive along x across the field (from 5 m inside its own goal line to 5 m before
the opponent's), looking ahead (vision restricted to 180 x 90 degrees), with every Table 1 noise on.
The world is run once per seed and its percepts recorded; then plain MCL and AMCL with each of the four
SampleLandmarkModel strategies (100 particles, systematic resampling, alpha_slow 0.1, alpha_fast 0.99)
localize on the same percepts with the same random numbers (common random numbers). Errors are
against the true position at each percept, over all percepts of all seeds.

Kidnap recovery: a second run per seed in which the agent is teleported 15 m mid-run (12 m back, 9 m
sideways) without the percept's flag, so that only the filter itself can notice: the number of
percepts until its error is under 0.1 m again.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..agent.belief import Belief
from ..agent.localizer import Localizer, filter_params, variant
from ..protocol.actions import Action, Actions
from ..protocol.percepts import Percepts
from ..seeding import stream
from ..sim.config import GameConfig
from ..sim.game import Game
from ..sim.roster import Roster

VARIANTS = {"mcl": None, "random": "random", "closest": "closest", "average": "average", "kfsf": "kfsf"}
PAPER_TABLE_3 = {"x": {"min": 0.000174046, "max": 3.43221, "mean": 1.18437}}
PAPER_TABLE_4 = {
    "random": {"max": 0.277, "mean": 0.142, "std": 0.064},
    "closest": {"max": 0.155, "mean": 0.079, "std": 0.050},
    "average": {"max": 0.090, "mean": 0.045, "std": 0.022},
    "kfsf": {"max": 0.084, "mean": 0.033, "std": 0.022},
}
RECOVERED = 0.1  # m
KIDNAP_AFTER = 100  # percepts into the kidnap run
KIDNAP_JUMP = (-12.0, 9.0)  # m, team frame: 15 m


@dataclass
class Run:
    """What one scenario run recorded: the first percepts (GameInfo), the start, then per cycle the
    percepts, the commands and the true position (team frame)."""

    first: Percepts
    start: np.ndarray
    percepts: list
    commands: Actions
    truth: np.ndarray  # (T, 2)
    kidnap: int | None  # index of the first percept after the teleport


def record(seed: int, kidnap: bool = False) -> Run:
    """Run the scenario in the world and record it."""
    config = GameConfig.draw(seed, refereed=False)
    game = Game(config, Roster.full(1, 0))
    first = game.reset()
    w = game.world
    hl = config.field.half_length
    start = np.array([-hl + 5.0, 0.0])
    w.set_ball((0.0, -20.0, config.bodies.ball_radius))  # off the agent's path
    w.teleport([0], [start], "experiment")
    game.step(Actions.none(1))  # the idle cycle in which the agent is placed
    run = Actions.of([Action(drive=(100.0, 0.0, 0.0))])
    percepts, truth, at = [], [], None
    while w.player_pos[0, 0] < hl - 5.0:
        if kidnap and len(percepts) == KIDNAP_AFTER:
            # the percept does not say so: the filter must notice itself
            w.teleport([0], [w.player_pos[0, :2] + KIDNAP_JUMP], "kidnap", told=False)
            at = len(percepts)
        percepts.append(game.step(run).percepts)
        truth.append(w.player_pos[0, :2].copy())
    return Run(first, start, percepts, run, np.array(truth), at)


def localize(run: Run, strategy: str | None, seed: int, recorder=None, name: str = "") -> np.ndarray:
    """The estimated positions (T, 2) of one filter variant on a recorded run."""
    params = variant(filter_params(run.first), strategy)
    belief = Belief(run.first, Localizer(run.first, stream(seed, "agent", 0), params, start=run.start[None]))
    out = np.empty((len(run.percepts), 2))
    belief.commanded(run.commands)
    for k, p in enumerate(run.percepts):
        belief.update(p)
        belief.commanded(run.commands)
        out[k] = belief.pos[0]
        if recorder is not None:
            f = belief.localizer.filter
            recorder.localization(
                p.time, name, ["agent"], f.particles, f.weights, belief.pos, belief.cov, run.truth[k][None]
            )
    return out


def _stats(e: np.ndarray) -> dict:
    return {"min": float(e.min()), "max": float(e.max()), "mean": float(e.mean()), "std": float(e.std())}


def seed_errors(seed: int, recorder=None) -> tuple[dict, dict]:
    """One seed of E2: every variant's errors (T, 2) on the plain run, and the percepts it took to
    recover after the kidnap (None: never)."""
    plain, kid = record(seed), record(seed, kidnap=True)
    errors, recovery = {}, {}
    for v, strategy in VARIANTS.items():
        errors[v] = localize(plain, strategy, seed, recorder, v) - plain.truth
        e = np.linalg.norm(localize(kid, strategy, seed) - kid.truth, axis=1)[kid.kidnap :]
        ok = np.flatnonzero(e < RECOVERED)
        recovery[v] = int(ok[0]) + 1 if len(ok) else None  # percepts after the teleport
    return errors, recovery


def localization_experiment(seeds: int = 5, recorder=None, progress=None, on=None) -> dict:
    """Tables 3-4 and the kidnap recovery over `seeds` seeds (0 .. seeds-1), the seeds mapped on the
    backend `on` (`soccer.tools.parallel`; default: this process). With a `recorder`, seed 0 runs here
    and records its particle clouds."""
    from .parallel import Local

    on = on or Local(1)
    here = [0] if recorder is not None else []
    away = [s for s in range(seeds) if s not in here]
    per_seed = {s: seed_errors(s, recorder) for s in here}
    for i, result in on.imap(seed_errors, away):
        per_seed[away[i]] = result
        if progress:
            progress(len(per_seed), seeds)
    errors = {v: [per_seed[s][0][v] for s in range(seeds)] for v in VARIANTS}
    recovery = {v: [per_seed[s][1][v] for s in range(seeds)] for v in VARIANTS}
    out: dict = {}
    for v in VARIANTS:
        e = np.concatenate(errors[v])
        out[v] = {"x": _stats(np.abs(e[:, 0])), "y": _stats(np.abs(e[:, 1])), "abs": _stats(np.linalg.norm(e, axis=1))}
        # each seed's mean absolute error: the unit of independent replication (percepts of a run are not)
        out[v]["seed_means"] = [float(np.linalg.norm(x, axis=1).mean()) for x in errors[v]]
        r = recovery[v]
        finite = [x for x in r if x is not None]
        out[v]["kidnap_recovery_percepts"] = {
            "median": float(np.median(finite)) if len(finite) == len(r) else None,
            "max": max(finite) if len(finite) == len(r) else None,
            "runs": r,
        }
    out["kidnap_recovery_percepts"] = {
        v: {k: out[v]["kidnap_recovery_percepts"][k] for k in ("median", "max")} for v in VARIANTS
    }
    out["paper"] = {"table_3_mcl": PAPER_TABLE_3, "table_4": PAPER_TABLE_4}
    out["seeds"] = list(range(seeds))
    out["percepts"] = int(sum(len(e) for e in errors["kfsf"]))
    out["scenario"] = (
        "one agent at full drive along x from 5 m inside its goal line to 5 m before the other, "
        "pan 0, all Table 1 noise; 100 particles, systematic resampling, alpha_slow 0.1, "
        "alpha_fast 0.99; kidnap: a 15 m teleport after 100 percepts, not flagged"
    )
    return out


def localization_table(result: dict) -> str:
    """Tables 3 and 4 and the kidnap recovery as text, beside the paper's numbers, from the result of
    `localization_experiment`."""
    lines = []
    paper3, paper4 = result["paper"]["table_3_mcl"]["x"], result["paper"]["table_4"]
    mcl = result["mcl"]["x"]
    lines.append(f"Table 3: plain MCL, error in x (m), {result['percepts']} percepts of seeds {result['seeds']}")
    lines.append(f"{'':10s} {'ours':>10s} {'paper':>10s}")
    for k in ("min", "max", "mean"):
        lines.append(f"{k:10s} {mcl[k]:10.6f} {paper3[k]:10.6f}")
    lines.append("\nTable 4: AMCL, absolute error (m)")
    lines.append(
        f"{'':10s} {'max':>8s} {'mean':>8s} {'std':>8s}   {'paper max':>9s} {'mean':>7s} {'std':>7s}   "
        f"{'x mean':>7s} {'y mean':>7s}"
    )
    for v in VARIANTS:
        r, p = result[v]["abs"], paper4.get(v)
        paper = f"{p['max']:9.3f} {p['mean']:7.3f} {p['std']:7.3f}" if p else f"{'-':>9s} {'-':>7s} {'-':>7s}"
        lines.append(
            f"{v:10s} {r['max']:8.4f} {r['mean']:8.4f} {r['std']:8.4f}   {paper}   "
            f"{result[v]['x']['mean']:7.4f} {result[v]['y']['mean']:7.4f}"
        )
    lines.append("\nkidnap recovery (percepts until the error is under 0.1 m after a 15 m teleport, not flagged):")
    for v in VARIANTS:
        r = result["kidnap_recovery_percepts"][v]
        lines.append(
            f"{v:10s} median {r['median']}, max {r['max']}" if r["median"] is not None else f"{v:10s} not recovered"
        )
    return "\n".join(lines)
