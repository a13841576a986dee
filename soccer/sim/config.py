"""Constants of the field, bodies, coefficients, noise and timing, and the per-game draws.

Everything here is a frozen dataclass. Values follow the paper (section 2, Table 1, eqs. 35-38) and
the 2006 server (docs/protocol.md); where they disagree the paper wins and the server's value is an
option.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from dataclasses import field as _default

import numpy as np

from ..protocol.constants import (
    AGENT_STATE_EVERY,
    CATCH_MARGIN,
    DT,
    KICK_MARGIN,
    KICK_STEPS,
    RESTITUTION,
    STEPS_PER_PERCEPT,
    STEPS_PER_SECOND,
    Coefficients,
    Noise,
    check_ranges,
    finite,
    in_range,
    range_of,
    ranged,
    reach,
)
from ..protocol.field import Field
from ..protocol.percepts import GameInfo
from ..protocol.side import Side
from ..seeding import check_seed, stream

MAX_BALL_SPEED = 30.0  # m/s: the contacts are tested not to let a ball this fast through (tests/sim/test_collisions.py)
FIELD_LENGTH_RANGE = (100.0, 110.9)
FIELD_WIDTH_RANGE = (64.0, 75.9)
BALL_MASS_RANGE = (0.41, 0.45)
PHYSICS = ("event", "mujoco")


@dataclass(frozen=True)
class Bodies:
    """Masses and radii of the sphere agents and the ball (kg, m)."""

    # the ranges are GameInfo's: what a GameState may report
    agent_mass: float = ranged(75.0, *range_of(GameInfo, "agent_mass"))
    agent_radius: float = ranged(0.22, *range_of(GameInfo, "agent_radius"))
    # in GameState; the drive's top speed may not exceed it
    agent_max_speed: float = ranged(10.0, *range_of(GameInfo, "agent_max_speed"))
    ball_radius: float = ranged(0.111, *range_of(GameInfo, "ball_radius"))
    # kick and catch reach beyond contact (kick: centre to centre 0.401 m)
    kick_margin: float = ranged(KICK_MARGIN, *range_of(GameInfo, "kick_margin"))
    catch_margin: float = ranged(CATCH_MARGIN, *range_of(GameInfo, "catch_margin"))

    def __post_init__(self) -> None:
        check_ranges(self, "bodies")

    @property
    def kick_reach(self) -> float:
        return reach(self.agent_radius, self.ball_radius, self.kick_margin)

    @property
    def catch_reach(self) -> float:
        return reach(self.agent_radius, self.ball_radius, self.catch_margin)


def parse_field(text: str) -> tuple[float, float]:
    """Parse a field size `LENGTHxWIDTH` in metres, e.g. `105x68` (its range is checked by Field)."""
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*[xX]\s*([0-9]*\.?[0-9]+)\s*", text)
    if not m:
        raise ValueError(f"field size must look like LENGTHxWIDTH (e.g. 105x68), got {text!r}")
    return float(m.group(1)), float(m.group(2))


@dataclass(frozen=True)
class Timing:
    """Percept cycle and latencies, in physics steps of DT."""

    steps_per_percept: int = ranged(STEPS_PER_PERCEPT, 1, 100, "steps", integer=True)
    sense_latency_steps: int = ranged(0, 0, 100, "steps", integer=True)  # the 2006 server: 10 (0.1 s)
    action_latency_steps: int = ranged(0, 0, 100, "steps", integer=True)  # the 2006 server: 10 (0.1 s)
    agent_state_every: int = ranged(AGENT_STATE_EVERY, 1, 1000, "percepts", integer=True)
    kickoff_wait_s: float = ranged(1.0, 0.0, 600.0, "s")  # BeforeKickOff lasts this long unless kick-off is called
    half_time_s: float = ranged(300.0, 0.01, 3600.0, "s")
    halves: int = ranged(2, 1, 10, integer=True)

    def __post_init__(self) -> None:
        check_ranges(self, "timing")

    @property
    def cycle(self) -> float:
        """Seconds between percepts (and between an agent's commands)."""
        return self.steps_per_percept / STEPS_PER_SECOND

    @classmethod
    def server_2006(cls) -> Timing:
        """The 2006 server's 0.1 s sense and action latencies."""
        return cls(sense_latency_steps=10, action_latency_steps=10)


@dataclass(frozen=True)
class Contact:
    """Contact parameters: direct solref (-stiffness, -damping), reliable where the soft-contact
    model's positive solref is not. Stiffness 1e5 at the 2 ms substep (omega dt = 0.63): a 30 m/s
    ball sinks 8.5 cm into a post, under the 15 cm that would let it through."""

    # fewer than 5 substeps let a fast ball through posts and nets; softer contacts let it sink too
    # deep, stiffer ones are unstable at the 2 ms substep (docs/performance.md, docs/physics.md)
    substeps: int = ranged(5, 5, 50, integer=True)  # MuJoCo steps of DT / substeps inside every server step of DT
    stiffness: float = ranged(1.0e5, 5.0e4, 2.0e5, "N/m per kg")
    restitution: float = ranged(RESTITUTION, 0.05, 0.95)  # ball on ground, walls, posts and players
    net_restitution: float = ranged(0.1, 0.05, 0.95)  # nets swallow the ball
    # The ground's own contact with the ball (it has priority): the impedance ramps from 0 to 0.95
    # over 5 cm of penetration, so the bounce hardly depends on where in a substep the impact falls
    # (docs/calibration.md); the damping gives a restitution of 0.8 with that ramp, and the margin is
    # the resting penetration, so that the ball rests with its centre at its radius.
    ground_damping: float = ranged(79.0, 1.0, 1000.0)
    ground_impedance_width: float = ranged(0.05, 0.001, 0.2, "m")
    ground_margin: float = ranged(0.0107, 0.0, 0.05, "m")

    def __post_init__(self) -> None:
        check_ranges(self, "contact")

    def solref(self, restitution: float) -> tuple[float, float]:
        """Direct solref giving a restitution for a damped linear spring of this stiffness."""
        e = restitution
        zeta = -math.log(e) / math.sqrt(math.pi**2 + math.log(e) ** 2)
        return (-self.stiffness, -2.0 * zeta * math.sqrt(self.stiffness))

    def ground(self) -> dict:
        """solref, solimp and margin of the ground's contact with the ball."""
        return {
            "solref": [-self.stiffness, -self.ground_damping],
            "solimp": [0.0, 0.95, self.ground_impedance_width, 0.5, 2.0],
            "margin": self.ground_margin,
        }

    def solref_inelastic(self) -> tuple[float, float]:
        """Critically damped: players against players, goals and walls (the ball's own solref rules
        its contacts, by priority)."""
        return (-self.stiffness, -2.0 * math.sqrt(self.stiffness))


@dataclass(frozen=True)
class Rules:
    """The referee's rules (docs/protocol.md sections 6-7). Durations in game seconds, distances in m."""

    first_kickoff: str = "coin"  # who kicks off the first half: "coin" (seeded toss), "left", "right"
    offside: bool = True
    set_piece_pause_s: float = ranged(1.0, 0.0, 60.0, "s")  # before opponents are cleared and the ball may be played
    goal_pause_s: float = ranged(3.0, 0.0, 60.0, "s")  # after a goal, before the kick-off
    drop_ball_s: float = ranged(30.0, 1.0, 600.0, "s")  # a set piece nobody touches for this long restarts as PlayOn
    clear_radius: float = ranged(9.15, 1.0, 20.0, "m")  # opponents are kept this far from a set piece's ball
    clear_to: tuple[float, float] = (15.15, 17.15)  # and moved to a distance drawn from this range (m)
    goal_kick_distance: float = ranged(5.0, 0.5, 16.5, "m")  # the goal kick's spot, in front of the goal

    def __post_init__(self) -> None:
        if self.first_kickoff not in ("coin", "left", "right"):
            raise ValueError(f"first_kickoff must be 'coin', 'left' or 'right', got {self.first_kickoff!r}")
        if not isinstance(self.offside, (bool, np.bool_)):
            raise ValueError(f"offside must be True or False, got {self.offside!r}")
        check_ranges(self, "rules")
        lo, hi = (in_range("rules clear_to", v, self.clear_radius, 30.0, "m") for v in self.clear_to)
        if lo > hi:
            raise ValueError(f"rules clear_to must be a range (low, high), got {self.clear_to}")
        object.__setattr__(self, "clear_to", (lo, hi))


@dataclass(frozen=True)
class GameConfig:
    """Everything that fixes one game. Build with `GameConfig.draw(seed, ...)` for the per-game draws."""

    field: Field = _default(default_factory=Field)
    ball_mass: float = ranged(0.43, *range_of(GameInfo, "ball_mass"))  # the range: see GameInfo
    bodies: Bodies = _default(default_factory=Bodies)
    coefficients: Coefficients = _default(default_factory=Coefficients)
    noise: Noise = _default(default_factory=Noise)
    timing: Timing = _default(default_factory=Timing)
    contact: Contact = _default(default_factory=Contact)
    seed: int = 0
    refereed: bool = True  # False: the rule-free mode for experiments (no referee: PlayOn throughout, beam any time)
    referee: Rules = _default(default_factory=Rules)
    # "event": contact-free stretches in closed form (the paper's motion models, exactly), MuJoCo's
    # steps where a contact could begin; "mujoco": MuJoCo's steps throughout (the reference)
    physics: str = "event"

    def __post_init__(self) -> None:
        for name, kind in (
            ("field", Field),
            ("bodies", Bodies),
            ("coefficients", Coefficients),
            ("noise", Noise),
            ("timing", Timing),
            ("contact", Contact),
            ("referee", Rules),
        ):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(f"{name} must be a {kind.__name__}, got {getattr(self, name)!r}")
        check_ranges(self, "game")
        object.__setattr__(self, "seed", check_seed(self.seed))
        if not isinstance(self.refereed, (bool, np.bool_)):
            raise ValueError(f"refereed must be True or False, got {self.refereed!r}")
        if self.physics not in PHYSICS:
            raise ValueError(f"physics must be one of {', '.join(PHYSICS)}, got {self.physics!r}")
        c, b = self.coefficients, self.bodies
        top = c.F_dmax / c.xi_A
        if top > b.agent_max_speed:
            raise ValueError(
                f"the agents' top speed F_dmax / xi_A = {top:.3g} m/s exceeds agent_max_speed {b.agent_max_speed:g} m/s"
            )
        kick = c.F_kmax / c.xi_B * (1 - math.exp(-KICK_STEPS * DT * c.xi_B / self.ball_mass))
        if kick > MAX_BALL_SPEED:
            raise ValueError(
                f"a full kick would send the ball at {kick:.3g} m/s, over the {MAX_BALL_SPEED:g} m/s up to "
                f"which contacts hold (ball mass {self.ball_mass:g} kg, F_kmax {c.F_kmax:g} N)"
            )
        if self.referee.goal_kick_distance > self.field.penalty_depth:
            raise ValueError(
                f"the goal kick spot ({self.referee.goal_kick_distance:g} m) must lie in the penalty area "
                f"({self.field.penalty_depth:g} m deep)"
            )

    def stream(self, name: str, *index: int) -> np.random.Generator:
        """The random stream `name` of this game's seed (`soccer.seeding`)."""
        return stream(self.seed, name, *index)

    @classmethod
    def draw(
        cls,
        seed: int = 0,
        *,
        field_size: tuple[float, float] | None = None,
        ball_mass: float | None = None,
        **kwargs,
    ) -> GameConfig:
        """Draw field length U[100, 110.9], width U[64, 75.9] and ball mass U[0.41, 0.45] from the seed;
        `field_size` (length, width) and `ball_mass` fix them instead."""
        # the per-game draws keep the stream they have had since the first release, so that every
        # seed keeps its field and ball; it is independent of the named streams of soccer.seeding
        rng = np.random.default_rng([check_seed(seed), 0x5EED])
        length = rng.uniform(*FIELD_LENGTH_RANGE)
        width = rng.uniform(*FIELD_WIDTH_RANGE)
        mass = rng.uniform(*BALL_MASS_RANGE)
        if field_size is not None:
            length, width = (finite("field length", field_size[0]), finite("field width", field_size[1]))
        if ball_mass is not None:
            mass = finite("game ball_mass", ball_mass)
        base = kwargs.pop("field", Field())
        fld = dataclasses.replace(base, length=float(length), width=float(width))
        return cls(field=fld, ball_mass=float(mass), seed=seed, **kwargs)

    def game_info(self, unum: int, side: Side) -> GameInfo:
        """What the first GameState tells agent `unum` of `side` about this game."""
        f, b, t = self.field, self.bodies, self.timing
        return GameInfo(
            int(unum),
            Side(side),
            f.length,
            f.width,
            f.wall_height,
            f.goal_width,
            f.goal_depth,
            f.goal_height,
            2 * f.border,
            b.agent_mass,
            b.agent_radius,
            b.agent_max_speed,
            b.ball_radius,
            self.ball_mass,
            step=DT,
            percept_interval=t.cycle,
            kick_margin=b.kick_margin,
            catch_margin=b.catch_margin,
        )

    def monitor_constants(self) -> dict[str, float]:
        """The constants of the monitor's Init message (`soccer.protocol.monitor.INIT_KEYS`)."""
        f, b = self.field, self.bodies
        return {
            "FieldLength": f.length,
            "FieldWidth": f.width,
            "FieldHeight": f.wall_height,
            "GoalWidth": f.goal_width,
            "GoalDepth": f.goal_depth,
            "GoalHeight": f.goal_height,
            "BorderSize": 2 * f.border,
            "AgentRadius": b.agent_radius,
            "BallRadius": b.ball_radius,
        }

    def constants(self) -> dict:
        """The game's constants as plain JSON-able values (for logs and GameState)."""
        c = self.coefficients
        return {
            "ball_mass": self.ball_mass,
            "agent_mass": self.bodies.agent_mass,
            "agent_radius": self.bodies.agent_radius,
            "ball_radius": self.bodies.ball_radius,
            "kick_margin": self.bodies.kick_margin,
            "field_length": self.field.length,
            "field_width": self.field.width,
            "goal_width": self.field.goal_width,
            "goal_depth": self.field.goal_depth,
            "goal_height": self.field.goal_height,
            "F_dmax": c.F_dmax,
            "xi_A": c.xi_A,
            "F_kmax": c.F_kmax,
            "xi_B": c.xi_B,
            "dt": DT,
            "substeps": self.contact.substeps,
            "physics": self.physics,
            "percept_interval": self.timing.cycle,
            "noise_drive": self.noise.drive,
            "noise_kick_power": self.noise.kick_power,
            "seed": self.seed,
        }
