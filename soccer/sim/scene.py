"""Assemble models/ into one MjModel for a game: the field at its size, the goals, walls, landmark
sites, the ball and every player of the roster; and the exported scene, which adds the field lines
and drives the players through motors.

The physics model is what the world steps, made cheap without changing a trajectory: each wall is its
own static body (in one body, their bounding box would cover the field and pair with every moving
body in the broadphase), the line geoms (which never collide) are left out, and actuation is
disabled: the world writes the drive forces to `qfrc_applied`, clamped as the motors' ctrlrange
clamps `ctrl`. The exported scene has the lines and the motors, and steps the same.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from importlib import resources

import mujoco
import numpy as np

from ..protocol.constants import DT
from ..protocol.side import Side
from .config import GameConfig
from .roster import Roster, Slot

TEAM_RGBA = ((0.15, 0.3, 0.95, 1.0), (0.95, 0.2, 0.15, 1.0))
_THICK = 1.0  # walls are this thick, so that nothing tunnels through them
_NET = 0.2  # nets are boxes this thick, outside the goal box
_CIRCLE_SEGMENTS = 48


def _model_file(name: str) -> str:
    return str(resources.files("soccer.models").joinpath(name))


@dataclass(frozen=True)
class Scene:
    """A compiled game model and where its players and ball live in MjData's flat arrays."""

    model: mujoco.MjModel
    slots: tuple[Slot, ...]
    landmark_names: tuple[str, ...]
    landmarks: np.ndarray  # (8, 3) global positions
    ball_body: int
    ball_qpos: int  # qpos[ball_qpos : +7] is the ball's position and orientation (x y z qw qx qy qz)
    ball_dof: int  # qvel[ball_dof : +6]
    player_qpos: np.ndarray  # (A, 2) qpos indices of x and y
    player_dof: np.ndarray  # (A, 2) qvel indices

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.slots)

    @property
    def n_players(self) -> int:
        return len(self.slots)

    def player_blocks(self) -> tuple[slice, slice]:
        """The players' x, y as one slice of qpos and one of qvel (a (A, 2) view of each is
        `qpos[q].reshape(-1, 2)`): the scene attaches every player's two slides in order."""
        out = []
        for idx in (self.player_qpos, self.player_dof):
            flat = idx.ravel()
            if not (np.diff(flat) == 1).all():
                raise RuntimeError(f"the players' joints are not one block of MjData: {flat.tolist()}")
            out.append(slice(int(flat[0]), int(flat[-1]) + 1))
        return out[0], out[1]


def start_position(slot: Slot, config: GameConfig) -> np.ndarray:
    """Where `init` places an agent: just inside its own goal line, spread out by unum (global, m)."""
    f = config.field
    x_team = -f.half_length + 1.0
    y_team = (slot.unum - 6) * min(3.0, (f.half_width - 1.0) / 5.5)
    sign = slot.side.sign
    return np.array([sign * x_team, sign * y_team, config.bodies.agent_radius])


def _box(body, default, name, centre, half):
    body.add_geom(default, name=name, pos=list(map(float, centre)), size=list(map(float, half)))


def _add_lines(spec: mujoco.MjSpec, config: GameConfig) -> None:
    f = config.field
    body, cls = spec.body("lines"), spec.find_default("line")
    hl, hw, w, z = f.half_length, f.half_width, f.line_width / 2, 0.002

    def segment(name, a, b):
        a, b = np.asarray(a, float), np.asarray(b, float)
        mid, d = (a + b) / 2, b - a
        length = float(np.hypot(*d))
        yaw = math.atan2(d[1], d[0])
        body.add_geom(
            cls,
            name=name,
            pos=[mid[0], mid[1], z],
            size=[length / 2 + w, w, 0.001],
            quat=[math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)],
        )

    segment("touch_line_1", (-hl, hw), (hl, hw))
    segment("touch_line_2", (-hl, -hw), (hl, -hw))
    segment("goal_line_l", (-hl, -hw), (-hl, hw))
    segment("goal_line_r", (hl, -hw), (hl, hw))
    segment("halfway_line", (0, -hw), (0, hw))
    for s, tag in ((-1, "l"), (1, "r")):
        for depth, half, kind in (
            (f.penalty_depth, f.penalty_half_width, "penalty"),
            (f.goal_area_depth, f.goal_width / 2 + f.goal_area_depth, "goal_area"),
        ):
            x0, x1 = s * hl, s * (hl - depth)
            segment(f"{kind}_{tag}_1", (x0, half), (x1, half))
            segment(f"{kind}_{tag}_2", (x0, -half), (x1, -half))
            segment(f"{kind}_{tag}_front", (x1, -half), (x1, half))
    angles = np.linspace(0, 2 * math.pi, _CIRCLE_SEGMENTS + 1)
    pts = f.centre_radius * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    for i in range(_CIRCLE_SEGMENTS):
        segment(f"centre_circle_{i}", pts[i], pts[i + 1])


def _add_goal(spec: mujoco.MjSpec, config: GameConfig, side: Side) -> None:
    """Posts and crossbar (boxes of line width), side, back and roof nets, behind the goal line of
    `side`'s goal."""
    f = config.field
    s = -side.sign  # the left team's goal is at -x
    tag = side.letter
    body = spec.body(f"goal_{side.lower}")
    post, net = spec.find_default("post"), spec.find_default("net")
    hw, lw, h, depth = f.goal_width / 2, f.line_width, f.goal_height, f.goal_depth
    x_line = s * f.half_length
    x_post = x_line + s * lw / 2  # posts stand just behind the line: the goal line is the posts' front face
    for k, y in ((1, hw + lw / 2), (2, -(hw + lw / 2))):
        _box(body, post, f"post_{k}_{tag}", (x_post, y, h / 2), (lw / 2, lw / 2, h / 2))
    _box(body, post, f"crossbar_{tag}", (x_post, 0.0, h + lw / 2), (lw / 2, hw + lw, lw / 2))
    x_mid = x_line + s * (lw + depth) / 2
    half_depth = (depth - lw) / 2
    for k, y in ((1, hw + _NET / 2), (2, -(hw + _NET / 2))):
        _box(body, net, f"side_net_{k}_{tag}", (x_mid, y, h / 2), (half_depth, _NET / 2, h / 2))
    _box(body, net, f"back_net_{tag}", (x_line + s * (depth + _NET / 2), 0.0, h / 2), (_NET / 2, hw + _NET, h / 2))
    _box(body, net, f"roof_net_{tag}", (x_mid, 0.0, h + _NET / 2 + lw), (half_depth, hw + _NET, _NET / 2))


def _add_walls(spec: mujoco.MjSpec, config: GameConfig) -> None:
    """Four walls, each its own static body."""
    f = config.field
    cls = spec.find_default("wall")
    bx, by, hh = f.half_length + f.border, f.half_width + f.border, f.wall_height / 2
    t = _THICK / 2
    for name, centre, half in (
        ("wall_x_pos", (bx + t, 0, hh), (t, by + 2 * t, hh)),
        ("wall_x_neg", (-bx - t, 0, hh), (t, by + 2 * t, hh)),
        ("wall_y_pos", (0, by + t, hh), (bx + 2 * t, t, hh)),
        ("wall_y_neg", (0, -by - t, hh), (bx + 2 * t, t, hh)),
    ):
        _box(spec.worldbody.add_body(name=name), cls, name, centre, half)


def _build_spec(config: GameConfig, roster: Roster, visual: bool = False, goals: bool = True) -> mujoco.MjSpec:
    """The game's model; `visual` adds the field lines (the exported scene); without `goals`, no
    goals and walls (for bodies proven not to reach them, `soccer.sim.freeflight`)."""
    slots = roster.slots()
    if not slots:
        raise ValueError("the roster is empty: at least one agent must init before the game starts")
    spec = mujoco.MjSpec.from_file(_model_file("pitch.xml"))
    spec.option.timestep = DT / config.contact.substeps
    f = config.field
    ground = spec.geom("ground")
    ground.size = [f.half_length + f.border + _THICK, f.half_width + f.border + _THICK, 0.1]
    for key, value in config.contact.ground().items():
        setattr(ground, key, value)
    if visual:
        _add_lines(spec, config)
    if goals:
        _add_goal(spec, config, Side.LEFT)
        _add_goal(spec, config, Side.RIGHT)
        _add_walls(spec, config)
    names, landmarks = f.landmarks()
    marks = spec.body("landmarks")
    for n, p in zip(names, landmarks):
        marks.add_site(spec.find_default("landmark"), name=n, pos=list(map(float, p)))

    c, b = config.coefficients, config.bodies
    ball_spec = mujoco.MjSpec.from_file(_model_file("ball.xml"))
    bg = ball_spec.geom("ball")
    bg.size = [b.ball_radius, 0, 0]
    bg.mass = config.ball_mass
    bg.solref = list(config.contact.solref(config.contact.restitution))
    ball_spec.body("ball").pos = [0, 0, b.ball_radius]
    for j in ("x", "y", "z"):
        ball_spec.joint(j).damping = [c.xi_B, 0.0, 0.0]
    ball_spec.joint("z").ref = b.ball_radius  # qpos is the global position
    spec.attach(ball_spec, prefix="ball/", frame=spec.worldbody.add_frame())
    contact = config.contact
    for g in spec.geoms:
        if g.name.startswith(("side_net", "back_net", "roof_net")):
            g.solref = list(contact.solref(contact.net_restitution))
        elif g.name.startswith(("post", "crossbar", "wall")):
            g.solref = list(contact.solref_inelastic())

    for slot in slots:
        p = mujoco.MjSpec.from_file(_model_file("player.xml"))
        geom = p.geom("body")
        geom.size = [b.agent_radius, 0, 0]
        geom.mass = b.agent_mass
        geom.rgba = list(TEAM_RGBA[slot.side])
        geom.solref = list(config.contact.solref_inelastic())
        start = start_position(slot, config)
        for j, ref in zip(("x", "y"), start):
            p.joint(j).damping = [c.xi_A, 0.0, 0.0]
            p.joint(j).ref = float(ref)  # qpos is the global position, and qpos0 the start
        for a in ("drive_x", "drive_y"):
            p.actuator(a).ctrlrange = [-c.F_dmax, c.F_dmax]
        p.body("player").pos = list(map(float, start))
        spec.attach(p, prefix=f"{slot.name}/", frame=spec.worldbody.add_frame())
    return spec


def build_scene(config: GameConfig, roster: Roster, goals: bool = True, bare: bool = False) -> Scene:
    """Compile the game's physics model (no lines, actuation disabled; `goals`: with the goals and
    walls; `bare`: without the static bodies that hold no geom, such as the landmarks' sites, which
    cost every step some time and change nothing in the physics). Raises ValueError for an empty
    roster."""
    slots = roster.slots()
    spec = _build_spec(config, roster, goals=goals)
    if bare:
        for body in list(spec.worldbody.bodies):
            if not body.geoms and not body.bodies:
                spec.delete(body)
    model = spec.compile()
    model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_ACTUATION  # the drive goes to qfrc_applied
    names, landmarks = config.field.landmarks()
    ball_joint = model.joint("ball/x")  # then y, z and the ball joint: qpos x y z qw qx qy qz
    ball_dof = int(ball_joint.dofadr[0])

    def jidx(name, attr):
        return int(getattr(model.joint(name), attr)[0])

    player_qpos = np.array([[jidx(f"{s.name}/{a}", "qposadr") for a in "xy"] for s in slots])
    player_dof = np.array([[jidx(f"{s.name}/{a}", "dofadr") for a in "xy"] for s in slots])
    return Scene(
        model=model,
        slots=slots,
        landmark_names=names,
        landmarks=landmarks,
        ball_body=model.body("ball/ball").id,
        ball_qpos=int(ball_joint.qposadr[0]),
        ball_dof=ball_dof,
        player_qpos=player_qpos,
        player_dof=player_dof,
    )


def scene_xml(config: GameConfig, roster: Roster) -> str:
    """The assembled MJCF of a game: every physical parameter is in it, and its initial state (also the
    keyframe "start") is the start of the game, so that stepping it with plain `mujoco.mj_step`, five
    substeps per 0.01 s, with the drive forces in `ctrl`, is the world."""
    spec = _build_spec(config, roster, visual=True)
    model = spec.compile()
    spec.add_key(name="start", qpos=model.qpos0.tolist(), time=0.0)
    return spec.to_xml()
