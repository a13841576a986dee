"""E1: the paper's motion models against the noise-free world (Table 2), the Goto skill over 10 m
(Figure 3) and the dribble (Figure 4)."""

from __future__ import annotations

import dataclasses
import math
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..agent.belief import Belief
from ..agent.motion import MotionModel
from ..agent.skills import dribble_cycles, dribble_kick_power, goto
from ..agent.tracking import noise_free_belief
from ..protocol.actions import Action, Actions
from ..protocol.percepts import Percepts
from ..protocol.side import Side
from ..sim.config import GameConfig
from . import scenarios
from .files import write_file
from .trajectory import body_track, read_log

PAPER_TABLE_2 = {
    "agent": (0.001913, 0.000731),
    "ball_xy": (0.005004, 0.010815),
    "ball_z": (0.418519, 0.160649),
}


def _stats(err: np.ndarray, paper=None) -> dict:
    out = {"mean": float(np.mean(err)), "std": float(np.std(err)), "max": float(np.max(err)), "samples": int(err.size)}
    if paper is not None:
        out["paper_mean"], out["paper_std"] = paper
    return out


def sight(belief: Belief, percepts: Percepts) -> tuple[np.ndarray, np.ndarray | None]:
    """A single agent's belief updated with `percepts`: its position (2,) and the ball's (2,), None
    if unseen (seen: where its vision puts it)."""
    belief.update(percepts)
    pos = belief.pos[0]
    return pos, (pos + belief.ball_rel[0] if belief.ball_seen[0] else None)


def single_agent_world(config: GameConfig, agent_xy, ball_xy):
    """A noise-free, rule-free game with one agent and the ball placed, after one idle cycle so
    that the agent's percept shows the placement. Returns the game, the list its steps are
    recorded into (time, positions, velocities; from now), the agent's belief and its percepts."""
    game = scenarios.scenario_game(config)
    first = game.reset()
    game.world.set_ball((ball_xy[0], ball_xy[1], game.config.bodies.ball_radius))
    game.world.teleport([0], [agent_xy], "experiment")
    percepts = game.step(Actions.none(1)).percepts
    start = game.world.time
    rows: list = [(0.0, *game.world.body_states())]
    game.recorder = lambda t, p, v: rows.extend(zip(t - start, p, v))
    return game, rows, noise_free_belief(first), percepts


def model_of(config: GameConfig) -> MotionModel:
    """The motion model of a game, as its agents build it from GameInfo."""
    return MotionModel.from_info(config.game_info(1, Side.LEFT))


@dataclass
class GotoRun:
    """Figure 3: time (s), real and model-predicted distance to the destination (m)."""

    t: np.ndarray
    real: np.ndarray
    model: np.ndarray
    final_error: float
    max_overshoot: float


def goto_run(config: GameConfig, distance: float = 10.0, seconds: float = 10.0) -> GotoRun:
    """An agent at rest at the centre goes `distance` along +x with the Goto skill."""
    game, rows, agent, percepts = single_agent_world(config, (0.0, 0.0), (0.0, -10.0))
    model = agent.model
    target = np.array([distance, 0.0])
    commands = []
    for _ in range(int(round(seconds / model.cycle))):
        pos, _ = sight(agent, percepts)
        acts = goto(model, pos[None], agent.vel[:1], target[None])
        commands.append(acts.drive[0])
        percepts = game.step(acts).percepts
        agent.commanded(acts)
    t = np.array([r[0] for r in rows])
    x = np.array([r[1][1, :2] for r in rows])
    # the model's open-loop prediction of the same commands (eq. 11, cycle after cycle)
    p, v = x[0].copy(), np.zeros(2)
    pred = [p.copy()]
    steps = np.arange(1, int(round(model.cycle / model.step)) + 1) * model.step
    for drive in commands:
        F = model.drive_force(drive[:2])
        pred.extend(model.agent_position(steps, p, v, F))
        p, v = model.agent_position(model.cycle, p, v, F), model.agent_velocity(model.cycle, v, F)
    pred = np.array(pred)[: len(t)]
    real = np.linalg.norm(target - x, axis=1)
    along = x[:, 0] - target[0]
    return GotoRun(t, real, np.linalg.norm(target - pred, axis=1), float(real[-1]), float(max(along.max(), 0.0)))


@dataclass
class DribbleRun:
    """Figure 4: time (s), agent and ball speed (m/s), kick times, the closest the agent came to
    the ball between kicks (centre to centre, m) and its largest speed drop per step."""

    t: np.ndarray
    agent_speed: np.ndarray
    ball_speed: np.ndarray
    kick_times: list
    min_gap: float
    max_slowdown: float
    distance: float


def dribble_run(config: GameConfig, distance: float = 20.0, d: float = 1.0) -> DribbleRun:
    """An agent dribbles the ball `distance` along +x, kicking with eq. (41)'s idea (exact form:
    the ball is level again after a whole number of cycles, about d metres)."""
    b = config.bodies
    start_gap = math.sqrt((b.kick_reach - 0.03) ** 2 - (b.agent_radius - b.ball_radius) ** 2)
    game, rows, agent, percepts = single_agent_world(config, (-start_gap, 0.0), (0.0, 0.0))
    model = agent.model
    cycles = dribble_cycles(model, d)
    direction = np.array([1.0, 0.0])
    ball_vel = np.zeros(2)  # belief: from the model of the agent's own kicks
    since_kick = None
    kick_power = 0.0
    kick_times = []
    while True:
        pos, ball = sight(agent, percepts)
        if ball is None or ball[0] >= distance:
            break
        if since_kick is not None:
            since_kick += 1
        in_reach = math.hypot(*(ball - pos), model.agent_radius - model.ball_radius) <= model.kick_reach - 0.005
        kick = None
        if in_reach and (since_kick is None or since_kick >= cycles):
            kick_power = float(dribble_kick_power(model, agent.vel[0], ball_vel, direction, cycles))
            kick = (0.0, kick_power)
            since_kick = 0
            kick_times.append(rows[-1][0])
            v_kick = ball_vel.copy()
        acts = Actions.of([Action(drive=(100.0, 0.0, 0.0), kick=kick)])
        percepts = game.step(acts).percepts
        agent.commanded(acts)
        if since_kick is not None:
            elapsed = (since_kick + 1) * model.cycle
            ball_vel = model.ball_state(
                elapsed, np.zeros(2), v_kick, model.kick_force(kick_power) * direction, gravity=False
            )[1]
        if game.world.time > 4 * distance / model.v_AT:
            raise RuntimeError("the dribble did not reach its distance")
    t = np.array([r[0] for r in rows])
    pa = np.array([r[1][1] for r in rows])
    pb = np.array([r[1][0] for r in rows])
    va = np.linalg.norm(np.array([r[2][1] for r in rows]), axis=1)
    vb = np.linalg.norm(np.array([r[2][0] for r in rows]), axis=1)
    gap = np.linalg.norm(pb - pa, axis=1)
    return DribbleRun(t, va, vb, kick_times, float(gap.min()), float(max(0.0, -np.diff(va).min())), float(pb[-1, 0]))


@dataclass
class MotionResult:
    table: dict
    goto: GotoRun
    dribble: DribbleRun


def _table_2(config: GameConfig) -> dict:
    """The models' errors against the noise-free world of `config`: sprint (eq. 11), flat kick
    (eqs. 18, 29), 45 degree kick (eqs. 22, 34, and the bounce-aware height)."""
    model = model_of(config)
    with tempfile.TemporaryDirectory() as tmp:
        sprint = body_track(read_log(scenarios.sprint(Path(tmp) / "sprint.parquet", config))[0], "left_1")
        flat = body_track(read_log(scenarios.kick(Path(tmp) / "kick.parquet", config))[0], "ball")
        loft = body_track(
            read_log(scenarios.kick(Path(tmp) / "loft.parquet", config, elevation_deg=45.0, seconds=5.0))[0], "ball"
        )
    p0 = np.array([sprint["x"][0], sprint["y"][0]])
    agent = model.agent_position(sprint["t"], p0, np.zeros(2), np.array([model.coefficients.F_dmax, 0.0]))
    e_agent = np.linalg.norm(agent - np.stack([sprint["x"], sprint["y"]], axis=1), axis=1)
    ball_xy = model.ball_state(
        flat["t"], np.zeros(2), np.zeros(2), np.array([model.coefficients.F_kmax, 0.0]), gravity=False
    )[0]
    e_xy = np.linalg.norm(ball_xy - np.stack([flat["x"], flat["y"]], axis=1), axis=1)
    phi = math.radians(45.0)
    F = model.coefficients.F_kmax
    p, _ = model.ball_state(
        loft["t"],
        np.array([0.0, 0.0, model.ball_radius]),
        np.zeros(3),
        np.array([F * math.cos(phi), 0.0, F * math.sin(phi)]),
    )
    # the paper's height model has no bounce: it holds until the first landing; then the ball is
    # taken to lie on the ground
    z_paper = p[:, 2].copy()
    landed = np.flatnonzero((z_paper < model.ball_radius) & (loft["t"] > 0.2))
    if len(landed):
        z_paper[landed[0] :] = model.ball_radius
    z_bounce = model.ball_height_bounce(loft["t"], kick_fz=F * math.sin(phi))
    return {
        "agent": _stats(e_agent, PAPER_TABLE_2["agent"]),
        "ball_xy": _stats(e_xy, PAPER_TABLE_2["ball_xy"]),
        "ball_z": _stats(np.abs(z_paper - loft["z"]), PAPER_TABLE_2["ball_z"]),
        "ball_z_bounce": _stats(np.abs(z_bounce - loft["z"])),
    }


def motion_experiment(seed: int = 0) -> MotionResult:
    """E1: Table 2 (noise-free world against eqs. 11, 18/29 and 22/34), plus the bounce-aware
    height model, Goto (Figure 3) and Dribble (Figure 4), on the pure-MuJoCo world (what MuJoCo
    itself does); and Table 2 of the event-driven world, which in free flight is the model."""
    config = GameConfig.draw(seed, physics="mujoco")
    table = _table_2(config)
    event = _table_2(dataclasses.replace(config, physics="event"))
    table["event_driven"] = {k: event[k]["mean"] for k in ("agent", "ball_xy", "ball_z_bounce")}
    table["event_driven"]["note"] = (
        "the event-driven world advances contact-free stretches by the model's own "
        "closed form: in free flight it follows the model exactly (rounding only); "
        "MuJoCo steps the contacts (a lofted kick's take-off, the bounces)"
    )
    g = goto_run(config)
    d = dribble_run(config)
    table["goto"] = {
        "distance": 10.0,
        "final_error": g.final_error,
        "max_overshoot": g.max_overshoot,
        "model_vs_real_max": float(np.abs(g.real - g.model).max()),
    }
    table["dribble"] = {
        "distance": d.distance,
        "kicks": len(d.kick_times),
        "min_gap": d.min_gap,
        "contact_gap": config.bodies.agent_radius + config.bodies.ball_radius,
        "max_agent_slowdown_per_step": d.max_slowdown,
    }
    table["seed"] = seed
    table["scenarios"] = {
        "agent": "sprint, D = 100 from rest, 5 s",
        "ball_xy": "flat kick, K = 100, 10 s",
        "ball_z": "45 degree kick, K = 100, 5 s",
    }
    return MotionResult(table, g, d)


def write_figures(result: MotionResult, folder: str | Path) -> list[Path]:
    """Figures 3 and 4 as PNG files in `folder` (needs matplotlib)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    g, d = result.goto, result.dribble
    paths = []

    def save(fig, name: str) -> None:  # each figure all or nothing
        paths.append(
            write_file(folder / name, lambda tmp: fig.savefig(tmp, format="png", dpi=120, bbox_inches="tight"), "plot")
        )
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(g.t, g.real, label="world")
    ax.plot(g.t, g.model, "--", label="model (eq. 11)")
    ax.set(xlabel="time (s)", ylabel="distance to destination (m)", title="Figure 3: Goto over 10 m")
    ax.legend()
    save(fig, "fig3_goto.png")
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(d.t, d.agent_speed, label="agent")
    ax.plot(d.t, d.ball_speed, label="ball")
    for k in d.kick_times:
        ax.axvline(k, color="0.85", lw=0.8, zorder=0)
    ax.set(xlabel="time (s)", ylabel="speed (m/s)", title="Figure 4: Dribbling (kicks as grey lines)")
    ax.legend()
    save(fig, "fig4_dribble.png")
    return paths


def motion_table(table: dict, seed: int) -> str:
    """Table 2 as text, beside the paper's numbers, and the event-driven world's errors, from `MotionResult.table`."""
    lines = []
    lines.append(
        f"Table 2 (seed {seed}): absolute position error of the models against the noise-free pure-MuJoCo world, m"
    )
    lines.append(f"{'model':16s} {'mean':>10s} {'std':>10s} {'paper mean':>11s} {'paper std':>10s}")
    for key in ("agent", "ball_xy", "ball_z", "ball_z_bounce"):
        row = table[key]
        paper = (
            f"{row['paper_mean']:11.6f} {row['paper_std']:10.6f}" if "paper_mean" in row else f"{'-':>11s} {'-':>10s}"
        )
        lines.append(f"{key:16s} {row['mean']:10.6f} {row['std']:10.6f} {paper}")
    ev = table["event_driven"]
    lines.append(
        f"event-driven world (mean, m): agent {ev['agent']:.2g}, ball_xy {ev['ball_xy']:.2g}, ball_z_bounce "
        f"{ev['ball_z_bounce']:.4f}: {ev['note']}"
    )
    return "\n".join(lines)
