"""Constants of the field, bodies, coefficients, noise and timing, and the per-game draws.

Everything here is a frozen dataclass. Values follow the paper (section 2, Table 1, eqs. 35-38) and
the 2006 server (shared PROTOCOL.md); where they disagree the paper wins and the server's value is an
option.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass
from dataclasses import field as _default

import numpy as np

G = 9.81
DT = 0.01  # physics step (s)
STEPS_PER_PERCEPT = 20  # a percept every 0.2 s
KICK_STEPS = 10  # a kick's force acts for 10 physics steps
MAX_TEAM_SIZE = 11

FIELD_LENGTH_RANGE = (100.0, 110.9)
FIELD_WIDTH_RANGE = (64.0, 75.9)
BALL_MASS_RANGE = (0.41, 0.45)


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be finite, got {value}")
    return value


def _positive(name: str, value: float) -> float:
    value = _finite(name, value)
    if value <= 0:
        raise ValueError(f"{name} must be positive, got {value}")
    return value


@dataclass(frozen=True)
class Coefficients:
    """The paper's fitted motion-model coefficients (eqs. 35-38), SI units."""

    F_dmax: float = 308.0904  # N, drive force at D = 100
    xi_A: float = 190.65  # kg/s, agent linear drag
    F_kmax: float = 57.304638  # N, kick force at K = 100
    xi_B: float = 0.214785  # kg/s, ball linear drag

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            _positive(f.name, getattr(self, f.name))


@dataclass(frozen=True)
class Bodies:
    """Masses and radii of the sphere agents and the ball (kg, m)."""

    agent_mass: float = 75.0
    agent_radius: float = 0.22
    agent_max_speed: float = 10.0  # reported in GameState only, as the server did
    ball_radius: float = 0.111
    kick_margin: float = 0.07  # kick reach beyond contact, centre to centre 0.401 m
    catch_margin: float = 0.8  # catch reach beyond contact

    @property
    def kick_reach(self) -> float:
        return self.agent_radius + self.ball_radius + self.kick_margin

    @property
    def catch_reach(self) -> float:
        return self.agent_radius + self.ball_radius + self.catch_margin


@dataclass(frozen=True)
class Field:
    """Field geometry (m). Length and width are drawn per game unless fixed."""

    length: float = 105.0
    width: float = 68.0
    goal_width: float = 7.32
    goal_depth: float = 2.0
    goal_height: float = 2.0  # the paper's; the 2006 server used 1.6
    line_width: float = 0.08  # posts and crossbar are boxes of this width
    border: float = 5.0  # walls stand this far beyond every line
    wall_height: float = 40.0
    penalty_depth: float = 16.5
    penalty_half_width: float = 16.5 + 7.32 / 2
    goal_area_depth: float = 5.5
    centre_radius: float = 9.15

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            _positive(f.name, getattr(self, f.name))
        if self.goal_width >= self.width:
            raise ValueError(f"goal width must be below field width {self.width}, got {self.goal_width}")

    @property
    def half_length(self) -> float:
        return self.length / 2

    @property
    def half_width(self) -> float:
        return self.width / 2

    def landmarks(self) -> tuple[tuple[str, ...], np.ndarray]:
        """Names and global positions (8, 3) of the corner flags and goal posts.

        Flag 1 is at +y, flag 2 at -y; `_l` is the negative-x end (names stay global for both teams).
        """
        hl, hw, gw = self.half_length, self.half_width, self.goal_width / 2
        names = ("F1L", "F2L", "F1R", "F2R", "G1L", "G2L", "G1R", "G2R")
        pos = np.array(
            [
                [-hl, hw, 0.0],
                [-hl, -hw, 0.0],
                [hl, hw, 0.0],
                [hl, -hw, 0.0],
                [-hl, gw, 0.0],
                [-hl, -gw, 0.0],
                [hl, gw, 0.0],
                [hl, -gw, 0.0],
            ]
        )
        return names, pos


def parse_field(text: str) -> tuple[float, float]:
    """Parse a field size `LENGTHxWIDTH` in metres, e.g. `105x68`."""
    m = re.fullmatch(r"\s*([0-9]*\.?[0-9]+)\s*[xX]\s*([0-9]*\.?[0-9]+)\s*", text)
    if not m:
        raise ValueError(f"field size must look like LENGTHxWIDTH (e.g. 105x68), got {text!r}")
    return float(m.group(1)), float(m.group(2))


@dataclass(frozen=True)
class Noise:
    """Standard deviations of every noise source (paper Table 1). Each can be switched off alone.

    Angles in degrees, as in Table 1 and the protocol; the code converts to radians.
    """

    drive: float = 0.005  # multiplicative, per component, drawn once per drive command
    kick_power: float = 0.4  # additive, in power units (percent)
    kick_direction_rad: float = 0.02  # horizontal kick direction, radians (Table 1)
    kick_elevation_end_deg: float = 0.9  # at elevation 0 or 50 degrees
    kick_elevation_mid_deg: float = 4.5  # elsewhere
    kick_elevation_model: str = "paper"  # "paper": step as in Table 1; "server": linear between
    vision_distance: float = 0.000965  # relative: sigma = 0.000965 d
    vision_theta_deg: float = 0.1225
    vision_phi_deg: float = 0.1480
    pantilt_deg: float = 0.25
    agent_state_rounding: bool = True  # AgentState reports pan/tilt rounded to integer degrees

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if isinstance(v, float) and (not math.isfinite(v) or v < 0):
                raise ValueError(f"noise {f.name} must be finite and non-negative, got {v}")
        if self.kick_elevation_model not in ("paper", "server"):
            raise ValueError(
                f"kick_elevation_model must be 'paper' or 'server', got {self.kick_elevation_model!r}"
            )

    @classmethod
    def off(cls) -> "Noise":
        """Every noise source off (AgentState rounding too)."""
        return cls(0.0, 0.0, 0.0, 0.0, 0.0, "paper", 0.0, 0.0, 0.0, 0.0, False)

    def kick_elevation_sigma_deg(self, elevation_deg: np.ndarray) -> np.ndarray:
        """Sigma (deg) of the elevation noise at a clamped elevation in [0, 50] degrees."""
        e = np.asarray(elevation_deg, dtype=float)
        lo, hi = self.kick_elevation_end_deg, self.kick_elevation_mid_deg
        if self.kick_elevation_model == "paper":
            at_end = np.isclose(e, 0.0) | np.isclose(e, 50.0)
            return np.where(at_end, lo, hi)
        return lo + (hi - lo) * (1.0 - np.abs(e - 25.0) / 25.0)


@dataclass(frozen=True)
class Timing:
    """Percept cycle and latencies, in physics steps of DT."""

    steps_per_percept: int = STEPS_PER_PERCEPT
    sense_latency_steps: int = 0  # the 2006 server: 10 (0.1 s)
    action_latency_steps: int = 0  # the 2006 server: 10 (0.1 s)
    agent_state_every: int = 10  # AgentState in every 10th percept
    kickoff_wait_s: float = 1.0  # BeforeKickOff lasts this long unless kick-off is called
    half_time_s: float = 300.0
    halves: int = 2

    def __post_init__(self) -> None:
        for name in ("steps_per_percept", "agent_state_every", "halves"):
            if int(getattr(self, name)) < 1:
                raise ValueError(f"{name} must be at least 1, got {getattr(self, name)}")
        for name in ("sense_latency_steps", "action_latency_steps"):
            if int(getattr(self, name)) < 0:
                raise ValueError(f"{name} must be non-negative, got {getattr(self, name)}")
        _positive("half_time_s", self.half_time_s)
        if not math.isfinite(self.kickoff_wait_s) or self.kickoff_wait_s < 0:
            raise ValueError(f"kickoff_wait_s must be finite and non-negative, got {self.kickoff_wait_s}")

    @classmethod
    def server_2006(cls) -> "Timing":
        """The 2006 server's 0.1 s sense and action latencies."""
        return cls(sense_latency_steps=10, action_latency_steps=10)


@dataclass(frozen=True)
class Contact:
    """Contact parameters: direct solref (-stiffness, -damping), reliable where the soft-contact
    model's positive solref is not. Stiffness 1e5 at the 2 ms substep (omega dt = 0.63): a 30 m/s ball sinks 8.5 cm into a post, under the 15 cm that would let it through."""

    substeps: int = 5  # MuJoCo steps of DT / substeps inside every server step of DT
    stiffness: float = 1.0e5
    restitution: float = 0.8  # ball on ground, walls, posts and players
    net_restitution: float = 0.1  # nets swallow the ball
    # The ground's own contact with the ball (it has priority): the impedance ramps from 0 to 0.95
    # over 5 cm of penetration, so the bounce hardly depends on where in a substep the impact falls
    # (measured in the world: restitution 0.789-0.799, spread over the impact phase at most 0.008,
    # from 1 to 13 m/s; a step impedance spreads by 0.03); the damping is the one measured to give 0.8 with that ramp, and the margin the
    # resting penetration, so that the ball rests with its centre at its radius.
    ground_damping: float = 79.0
    ground_impedance_width: float = 0.05
    ground_margin: float = 0.0107

    def __post_init__(self) -> None:
        if int(self.substeps) != self.substeps or self.substeps < 1:
            raise ValueError(f"substeps must be a positive integer, got {self.substeps}")
        _positive("contact stiffness", self.stiffness)
        for name in ("restitution", "net_restitution"):
            e = getattr(self, name)
            if not 0 < e < 1:
                raise ValueError(f"{name} must be in (0, 1), got {e}")
        for name in ("ground_damping", "ground_impedance_width"):
            _positive(name, getattr(self, name))
        if not (math.isfinite(self.ground_margin) and self.ground_margin >= 0):
            raise ValueError(f"ground_margin must be finite and non-negative, got {self.ground_margin}")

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
    """The referee's rules (PROTOCOL.md sections 6-7). Durations in game seconds, distances in m."""

    first_kickoff: str = "coin"  # who kicks off the first half: "coin" (seeded toss), "left", "right"
    offside: bool = True
    set_piece_pause_s: float = 1.0  # before opponents are cleared and the ball may be played
    goal_pause_s: float = 3.0  # after a goal, before the kick-off
    drop_ball_s: float = 30.0  # a set piece nobody touches for this long restarts as PlayOn
    clear_radius: float = 9.15  # opponents are kept this far from a set piece's ball
    clear_to: tuple[float, float] = (15.15, 17.15)  # and moved to a distance drawn from this range
    goal_kick_distance: float = 5.0  # the goal kick's spot, in front of the goal

    def __post_init__(self) -> None:
        if self.first_kickoff not in ("coin", "left", "right"):
            raise ValueError(f"first_kickoff must be 'coin', 'left' or 'right', got {self.first_kickoff!r}")
        for name in ("set_piece_pause_s", "goal_pause_s", "drop_ball_s", "clear_radius", "goal_kick_distance"):
            _positive(name, getattr(self, name))
        lo, hi = self.clear_to
        if not (self.clear_radius <= lo <= hi):
            raise ValueError(f"clear_to must be a range beyond clear_radius {self.clear_radius}, got {self.clear_to}")


@dataclass(frozen=True)
class GameConfig:
    """Everything that fixes one game. Build with `GameConfig.draw(seed, ...)` for the per-game draws."""

    field: Field = _default(default_factory=Field)
    ball_mass: float = 0.43
    bodies: Bodies = _default(default_factory=Bodies)
    coefficients: Coefficients = _default(default_factory=Coefficients)
    noise: Noise = _default(default_factory=Noise)
    timing: Timing = _default(default_factory=Timing)
    contact: Contact = _default(default_factory=Contact)
    seed: int = 0
    rules: bool = True  # False: the rule-free mode for experiments (beam any time, time runs)
    referee: Rules = _default(default_factory=Rules)

    def __post_init__(self) -> None:
        _positive("ball mass", self.ball_mass)
        if int(self.seed) != self.seed or self.seed < 0:
            raise ValueError(f"seed must be a non-negative integer, got {self.seed}")

    @classmethod
    def draw(
        cls,
        seed: int = 0,
        *,
        field_size: tuple[float, float] | None = None,
        ball_mass: float | None = None,
        **kwargs,
    ) -> "GameConfig":
        """Draw field length U[100, 110.9], width U[64, 75.9] and ball mass U[0.41, 0.45] from the seed;
        `field_size` (length, width) and `ball_mass` fix them instead."""
        rng = np.random.default_rng([int(seed), 0x5EED])
        length = rng.uniform(*FIELD_LENGTH_RANGE)
        width = rng.uniform(*FIELD_WIDTH_RANGE)
        mass = rng.uniform(*BALL_MASS_RANGE)
        if field_size is not None:
            length, width = (_positive("field length", field_size[0]), _positive("field width", field_size[1]))
        if ball_mass is not None:
            mass = _positive("ball mass", ball_mass)
        base = kwargs.pop("field", Field())
        fld = dataclasses.replace(base, length=float(length), width=float(width))
        return cls(field=fld, ball_mass=float(mass), seed=int(seed), **kwargs)

    def constants(self) -> dict:
        """The game's constants as plain JSON-able values (for logs and GameState)."""
        c = self.coefficients
        return {
            "ball_mass": self.ball_mass,
            "agent_mass": self.bodies.agent_mass,
            "agent_radius": self.bodies.agent_radius,
            "ball_radius": self.bodies.ball_radius,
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
            "seed": self.seed,
        }
