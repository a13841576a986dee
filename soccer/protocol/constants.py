"""What the 2006 server documented and agents may rely on: timing, effector and perceptor rules, the
paper's Table 1 noise levels and its fitted motion coefficients (eqs. 35-38). SI units, radians.

The simulator is built from these values (as defaults of its configuration); agents are handed them
as parameters. Nothing here knows about the simulator.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

# ---------------------------------------------------------------------- timing
STEPS_PER_SECOND = 100  # times are steps / STEPS_PER_SECOND (steps * DT would print as 5.6000000000000005)
DT = 1.0 / STEPS_PER_SECOND  # physics step, s
STEPS_PER_PERCEPT = 20  # a percept every 0.2 s
KICK_STEPS = 10  # a kick's force acts for 10 physics steps
AGENT_STATE_EVERY = 10  # AgentState in every 10th percept
G = 9.81

# ---------------------------------------------------------------------- effectors
MAX_TEAM_SIZE = 11
DRIVE_MAX = 100.0  # percent of F_dmax: the length of a drive vector is clipped to this
KICK_MARGIN = 0.07  # kick reach beyond contact, m (centre to centre 0.401 m)
CATCH_MARGIN = 0.8  # catch reach beyond contact, m
KICK_ELEVATION_MAX_DEG = 50.0
KICK_ELEVATION_MAX = math.radians(KICK_ELEVATION_MAX_DEG)  # elevation clamped to [0, 50] degrees
KICK_POWER_MIN, KICK_POWER_MAX = 1.0, 100.0  # power clamped to [1, 100] percent
PAN_STEP_MAX = math.radians(90.0)  # a pantilt command moves pan at most this far
TILT_STEP_MAX = math.radians(10.0)
PAN_LIMIT = math.pi  # pan in [-180, 180] degrees
TILT_LIMIT = math.radians(10.0)  # tilt in [-10, 10] degrees
BATTERY_DRAIN = 1.0 / 432000.0  # percent per newton and step of driving
MAX_MESSAGE = 20  # characters of a say message


def reach(agent_radius: float, ball_radius: float, margin: float) -> float:
    """Centre-to-centre distance (m) within which a kick or a catch takes effect: contact plus its
    margin (the kick's 0.22 + 0.111 + 0.07 = 0.401 m)."""
    return agent_radius + ball_radius + margin


# ---------------------------------------------------------------------- perceptors
HALF_FOV_H = math.radians(90.0)  # 180 degrees horizontally around pan
HALF_FOV_V = math.radians(45.0)  # 90 degrees in latitude around tilt
MIN_DISTANCE = 0.1  # closer objects are not reported
HEAR_RANGE = 50.0
HEAR_INTERVAL = 0.4  # at most one message per speaker team every 0.4 s per listener
TEMPERATURE = 23.0

# ---------------------------------------------------------------------- contacts
RESTITUTION = 0.8  # the ball's bounce off the ground, walls, posts and players


def finite(name: str, value) -> float:
    """`value` as a finite float, or ValueError naming it."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite, got {v}")
    return v


def in_range(name: str, value, lo: float, hi: float, unit: str = "", integer: bool = False):
    """`value` if it is a number in [lo, hi] (an integer if `integer`), else ValueError naming the
    value and the range."""
    if integer:
        if (
            isinstance(value, (bool, np.bool_))
            or not isinstance(value, (int, np.integer, float, np.floating))
            or (not float(value).is_integer())
        ):
            raise ValueError(f"{name} must be an integer in [{lo:g}, {hi:g}]{unit and ' ' + unit}, got {value!r}")
        value = int(value)
    else:
        if isinstance(value, (bool, np.bool_)):
            raise ValueError(f"{name} must be a number, got {value!r}")
        value = finite(name, value)
    if not lo <= value <= hi:
        raise ValueError(f"{name} must be in [{lo:g}, {hi:g}]{unit and ' ' + unit}, got {shown(value)}")
    return value


def shown(value: float) -> str:
    """A number as it was given: the shortest text that reads back as the same float (0.1999999 stays
    0.1999999, where :g shows 0.2), without a trailing .0."""
    return repr(float(value)).removesuffix(".0")


def ranged(default, lo: float, hi: float, unit: str = "", integer: bool = False):
    """A dataclass field with its valid range, which `check_ranges` enforces and `ranges` lists
    (`dataclasses.MISSING` as the default: a field without one)."""
    return dataclasses.field(default=default, metadata={"range": (lo, hi, unit, integer)})


def range_of(cls, name: str) -> tuple[float, float, str, bool]:
    """(lo, hi, unit, integer) of a ranged field of a dataclass: to state a rule once and use it twice."""
    return next(f.metadata["range"] for f in dataclasses.fields(cls) if f.name == name)


def check_ranges(obj, what: str) -> None:
    """Check (and normalise to float or int) every ranged field of a frozen dataclass instance."""
    for f in dataclasses.fields(obj):
        r = f.metadata.get("range")
        if r is not None:
            object.__setattr__(obj, f.name, in_range(f"{what} {f.name}", getattr(obj, f.name), *r))


def ranges(cls) -> list[tuple[str, object, float, float, str]]:
    """(field, default, minimum, maximum, unit) of every ranged field of a dataclass: its documentation."""
    return [(f.name, f.default, *f.metadata["range"][:3]) for f in dataclasses.fields(cls) if "range" in f.metadata]


@dataclass(frozen=True)
class Coefficients:
    """The paper's fitted motion-model coefficients (eqs. 35-38), SI units: the world is calibrated
    to them and agents model with them."""

    F_dmax: float = ranged(308.0904, 10.0, 2000.0, "N")  # drive force at D = 100
    xi_A: float = ranged(190.65, 10.0, 2000.0, "kg/s")  # agent linear drag
    F_kmax: float = ranged(57.304638, 1.0, 500.0, "N")  # kick force at K = 100
    xi_B: float = ranged(0.214785, 0.01, 10.0, "kg/s")  # ball linear drag

    def __post_init__(self) -> None:
        check_ranges(self, "coefficient")


@dataclass(frozen=True)
class Noise:
    """Standard deviations of every noise source (paper Table 1). Each can be switched off alone
    (0 switches it off; its random stream is unaffected, see `soccer.seeding`).

    Angles in degrees, as in Table 1 and the protocol; `kick_direction_rad` in radians as Table 1.
    """

    drive: float = ranged(0.005, 0.0, 0.5)  # multiplicative, per component, drawn once per drive command
    kick_power: float = ranged(0.4, 0.0, 20.0, "%")  # additive, in power units (percent)
    kick_direction_rad: float = ranged(0.02, 0.0, 0.5, "rad")  # horizontal kick direction (Table 1)
    kick_elevation_end_deg: float = ranged(0.9, 0.0, 20.0, "deg")  # at elevation 0 or 50 degrees
    kick_elevation_mid_deg: float = ranged(4.5, 0.0, 20.0, "deg")  # elsewhere
    kick_elevation_model: str = "paper"  # "paper": step as in Table 1; "server": linear between
    vision_distance: float = ranged(0.000965, 0.0, 0.1)  # relative: sigma = 0.000965 d
    vision_theta_deg: float = ranged(0.1225, 0.0, 10.0, "deg")
    vision_phi_deg: float = ranged(0.1480, 0.0, 10.0, "deg")
    pantilt_deg: float = ranged(0.25, 0.0, 10.0, "deg")
    agent_state_rounding: bool = True  # AgentState reports pan/tilt rounded to integer degrees

    def __post_init__(self) -> None:
        check_ranges(self, "noise")
        if self.kick_elevation_model not in ("paper", "server"):
            raise ValueError(f"kick_elevation_model must be 'paper' or 'server', got {self.kick_elevation_model!r}")
        if not isinstance(self.agent_state_rounding, (bool, np.bool_)):
            raise ValueError(f"agent_state_rounding must be True or False, got {self.agent_state_rounding!r}")

    @classmethod
    def off(cls) -> Noise:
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

    @property
    def vision_sigma(self) -> tuple[float, float, float]:
        """(relative distance sigma, theta sigma rad, phi sigma rad) of vision."""
        return (self.vision_distance, math.radians(self.vision_theta_deg), math.radians(self.vision_phi_deg))
