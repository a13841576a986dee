"""Skills: a goal and the agent's beliefs in, effector commands out (paper section 3.6).

Everything is in the agent's team frame (the frame `drive` uses), arrays over agents (A, 2).
Skills read beliefs only (what the agent estimated from its percepts and its own commands), never
the simulator's ground truth. Skills that command effectors return `Actions`; the others compute
what a decision needs (kick powers, interception points). Commands change once per percept cycle
(`model.cycle`).

Goto follows eq. (40): full force while the agent, coasting from where one more cycle of full force
would take it, would stop short of the target (D_dest > D_stop); in the last cycle the force is the
one after which the coast ends on the target. Commands only change every percept cycle (0.2 s), so
eq. (40) is applied to the state one cycle ahead (eqs. 11 and 40 give the rest point
p + tau_A v + F / xi_A T in closed form); deciding on the current state, as the paper writes it,
would overshoot by up to v T = 0.32 m.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from localization.geometry import dot, nan_to_zero, norm, unit

from ..compiled import arg, kernels
from ..protocol.actions import Actions
from ..protocol.constants import PAN_LIMIT, PAN_STEP_MAX
from .motion import MotionModel


def _drive(percent_xy: np.ndarray) -> np.ndarray:
    out = np.zeros(percent_xy.shape[:-1] + (3,))
    out[..., :2] = percent_xy
    return out


def goto_drive(model: MotionModel, pos, vel, target) -> np.ndarray:
    """Drive commands (A, 3), percent, that bring agents at `pos` moving at `vel` to rest on `target`."""
    pos, vel, target = (np.asarray(a, float) for a in (pos, vel, target))
    need = target - (pos + model.tau_A * vel)  # what the coast alone leaves to do (eq. 40)
    force = model.coefficients.xi_A * need / model.cycle  # the force for one cycle that ends the coast on target
    return _capped(model, force)


def meet_drive(model: MotionModel, pos, vel, target) -> np.ndarray:
    """Drive commands (A, 3), percent, that bring agents at `pos` moving at `vel` onto `target` one percept
    cycle from now, at whatever speed: eq. (11) over one cycle solved for the force, capped at full force
    (in the direction of the uncapped one)."""
    pos, vel, target = (np.asarray(a, float) for a in (pos, vel, target))
    decay = 1 - math.exp(-model.cycle / model.tau_A)
    coast = pos + model.tau_A * vel * decay  # where the agent is one cycle on with the drive off
    force = model.coefficients.xi_A * (target - coast) / (model.cycle - model.tau_A * decay)
    return _capped(model, force)


def _capped(model: MotionModel, force: np.ndarray) -> np.ndarray:
    """Drive commands (..., 3), percent, for drive forces (..., 2) in N, capped at full force along each."""
    F = norm(force)[..., None]
    scale = np.minimum(1.0, model.coefficients.F_dmax / np.maximum(F, 1e-300))
    return _drive(force * scale / model.coefficients.F_dmax * 100.0)


def goto(model: MotionModel, pos, vel, target) -> Actions:
    """Goto for agents (A, 2): the drive of `goto_drive` as their actions."""
    return Actions.drives(goto_drive(model, pos, vel, target))


def dribble_cycles(model: MotionModel, d: float) -> int:
    """Whole percept cycles an agent at top speed needs to cover about d metres (at least 2)."""
    return max(2, int(round(d / (model.v_AT * model.cycle))))


def dribble_kick_power(model: MotionModel, agent_vel, ball_vel, direction, cycles: int):
    """Kick power (percent) so that the ball, kicked along `direction`, is level with the agent again
    after `cycles` percept cycles while the agent runs at full drive along it: the displacement of
    eq. (11) over that time equals the ball's of eqs. (18), (27) and (29), keeping the ball's own
    speed (eq. 41 drops it)."""
    u = unit(np.asarray(direction, float))
    t = cycles * model.cycle
    v_a, v_b = dot(agent_vel, u), dot(ball_vel, u)
    x_agent = model.v_AT * t + model.tau_A * (v_a - model.v_AT) * (1 - math.exp(-t / model.tau_A))
    force = model.kick_force_for_displacement(x_agent, t, v_b)
    return np.clip(force / model.coefficients.F_kmax * 100.0, 1.0, 100.0)


def kick_power_for(model: MotionModel, distance, arrive_speed=0.0):
    """Power (percent, clamped to [1, 100]) of a flat kick that passes `distance` at `arrive_speed`."""
    return np.clip(model.kick_power_for_arrival(distance, arrive_speed), 1.0, 100.0)


def behind_ball(model: MotionModel, ball, target, gap: float = 0.02):
    """Where to stand to kick the ball towards `target`: on the line, just out of contact."""
    ball, target = np.asarray(ball, float), np.asarray(target, float)
    return ball - unit(target - ball) * _behind(model, gap)


def _behind(model: MotionModel, gap: float = 0.02) -> float:
    """How far behind the ball's centre `behind_ball` stands the agent's."""
    return model.agent_radius + model.ball_radius + gap


def kick_to(
    model: MotionModel, pos, vel, ball, target, power, tolerance: float = math.radians(5.0), ball_vel=None
) -> Actions:
    """Actions (A agents) that kick the ball towards `target` with `power` (percent): a flat kick for
    agents in reach and aligned within `tolerance`, who stop driving; a run for the others. The kick
    direction is always agent -> ball, so an agent first goes behind the ball, around it if it stands
    in front. Without `ball_vel` the ball is taken at rest and the agent comes to rest on the spot behind
    it (`goto_drive`, E3's passer); with it (A, 2), an agent within MEET of the spot behind where the ball
    will be one cycle on drives to be there then (`meet_drive`), so that it is in reach at the next
    percept instead of coming to rest behind a ball that has rolled on."""
    drive, kick, mask = kick_to_commands(model, pos, vel, ball, target, power, tolerance, ball_vel)
    return dataclasses.replace(Actions.drives(drive), kick=kick, kick_mask=mask)


MEET = 1.0  # m from the spot behind a rolling ball within which kick_to meets it rather than comes to rest


def kick_to_commands(
    model: MotionModel, pos, vel, ball, target, power, tolerance: float = math.radians(5.0), ball_vel=None
):
    """`kick_to` as arrays: drive (A, 3), kick (A, 2) and kick mask (A,)."""
    pos, vel, ball, target = (np.asarray(a, float) for a in (pos, vel, ball, target))
    rolling = ball_vel is not None
    ball_vel = np.zeros_like(ball) if ball_vel is None else np.asarray(ball_vel, float)
    compiled = kernels() if _agents(pos, vel, ball, target, ball_vel) else None
    if compiled is not None:
        drive, kick = np.empty((len(pos), 3)), np.empty(len(pos), bool)  # the same numbers, by soccer.kernels
        radii = np.array([model.agent_radius - model.ball_radius, model.kick_reach, _behind(model), MEET])
        args = (arg(pos), arg(vel), arg(ball), arg(ball_vel), rolling, arg(target), math.cos(tolerance), radii)
        compiled.kick_to(*args, motion_terms(model), drive, kick)
        return drive, _kicks(power, kick.shape), kick
    u = unit(target - ball)
    to_ball = ball - pos
    dist = norm(to_ball)
    cos = dot(unit(to_ball), u)
    # the kick reach is centre to centre in 3-D, and the ball's centre is lower than the agent's
    centres = np.hypot(dist, model.agent_radius - model.ball_radius)
    kick = (centres <= model.kick_reach) & (cos >= math.cos(tolerance))
    spot = behind_ball(model, ball, target)
    if rolling:  # behind where the ball will be one cycle on (eq. 29: its displacement from 0)
        spot = spot + model.rolling_ball(model.cycle, 0.0, ball_vel)
    in_front = dot(pos - ball, u) > -0.1
    side = np.stack([-u[..., 1], u[..., 0]], axis=-1)
    side = np.where((dot(pos - ball, side) >= 0)[..., None], side, -side)
    detour = ball + side * 0.6 - u * 0.3
    goal = np.where((in_front & ~kick)[..., None], detour, spot)
    drive = goto_drive(model, pos, vel, goal)
    if rolling:  # near the spot: be on it at the next percept
        near = ~in_front & (norm(spot - pos) <= MEET)
        drive = np.where(near[..., None], meet_drive(model, pos, vel, spot), drive)
    drive = np.where(kick[..., None], 0.0, drive)
    return drive, _kicks(power, kick.shape), kick


def motion_terms(model: MotionModel) -> np.ndarray:
    """What the compiled skills take of the motion model: tau_A, v_AT, xi_A, F_dmax, the cycle and tau_B."""
    terms = (model.tau_A, model.v_AT, model.coefficients.xi_A, model.coefficients.F_dmax, model.cycle, model.tau_B)
    return np.array(terms)


def _agents(*arrays) -> bool:
    """Whether `arrays` are all (A, 2), one row per agent: what the compiled skills take."""
    shape = arrays[0].shape
    return len(shape) == 2 and shape[1] == 2 and all(a.shape == shape for a in arrays)


def _kicks(power, shape) -> np.ndarray:
    """Flat kicks (..., 2) of `power` for agents of `shape`."""
    power = np.broadcast_to(np.asarray(power, float), shape)
    return np.stack([np.zeros_like(power), power], axis=-1)


def intercept(model: MotionModel, pos, vel, ball, ball_vel, horizon: float = 6.0, step: float = 0.05):
    """The earliest point on the ball's predicted path (eq. 29) that the agent reaches no later than
    the ball, and when: (points (A, 2), times (A,)). Where no point is reached within the horizon,
    the ball's rest point and the time to reach it."""
    pos, vel, ball, ball_vel = (arg(a) for a in (pos, vel, ball, ball_vel))
    times = np.arange(0.0, horizon + step / 2, step)  # (T,)
    compiled = kernels() if _agents(pos, vel, ball, ball_vel) else None
    if compiled is not None:
        point, when = np.empty(pos.shape), np.empty(len(pos))  # the same numbers, by soccer.kernels
        compiled.intercept(pos, vel, ball, ball_vel, times, model.tau_A, model.v_AT, model.tau_B, point, when)
        return point, when
    path = model.rolling_ball(times.reshape((-1,) + (1,) * (ball.ndim - 1)), ball, ball_vel)  # (T, A, 2)
    ok = model.can_reach(pos[None], vel[None], path, times[:, None])  # (T, A)
    first = np.argmax(ok, axis=0)
    found = ok.any(axis=0)
    idx = np.arange(pos.shape[0]) if pos.ndim > 1 else 0
    rest = model.rest_point(ball, ball_vel)
    point = np.where(found[..., None], path[first, idx], rest)
    when = np.where(found, times[first], np.nan)
    late = ~found
    if late.any():  # the time to the rest point, for those only (Newton's method is the dear part)
        when[late] = model.time_to_reach(pos[late], vel[late], rest[late])
    return point, when


def look_at_ball(seen, bearing, pan, believed=None, sweep=None):
    """Pan commands (A,) that keep the ball in view, and the sweep directions (A,) for the next call:
    turn by the ball's bearing when it is seen (theta, relative to the pan), else towards where the
    agent believes it is (`believed`: azimuth in the team frame, NaN if unknown), else turn 90
    degrees, sweeping back at the pan limits. The camera cannot cross +-180 degrees, so a turn to a
    direction goes the way that stays inside them."""
    seen = np.asarray(seen, bool)
    pan = np.asarray(pan, float)
    sweep = np.ones_like(pan) if sweep is None else np.asarray(sweep, float)
    sweep = np.where(np.abs(pan + sweep * PAN_STEP_MAX) > PAN_LIMIT + 1e-9, -sweep, sweep)
    turn = sweep * PAN_STEP_MAX
    if believed is not None:
        believed = np.asarray(believed, float)
        turn = np.where(np.isfinite(believed), nan_to_zero(believed) - pan, turn)  # both in [-pi, pi]
    turn = np.where(seen, nan_to_zero(bearing), turn)
    return np.clip(turn, -PAN_STEP_MAX, PAN_STEP_MAX), sweep
