"""Skills in the noise-free world, acting on beliefs from percepts: Goto (eq. 40), Dribble (eq. 41),
kick towards a target, intercept."""

import math

import numpy as np
import pytest

from localization.geometry import nan_to_zero
from soccer.agent.motion import MotionModel
from soccer.agent.skills import goto, goto_drive, intercept, kick_power_for, kick_to, meet_drive
from soccer.protocol.actions import Action, Actions
from soccer.protocol.constants import PAN_STEP_MAX
from soccer.sim.config import GameConfig
from soccer.tools.motion_experiment import dribble_run, goto_run, sight, single_agent_world


@pytest.mark.parametrize("seed", [0, 1])
def test_goto_over_10_m_stops_on_target_without_overshoot(seed):
    run = goto_run(GameConfig.draw(seed), distance=10.0, seconds=10.0)
    assert run.final_error < 0.05
    assert run.max_overshoot <= 0.02
    # the model predicts the world's distance to the destination (Figure 3's two curves)
    assert np.abs(run.real - run.model).max() < 0.005
    # it never oscillates: the distance never grows
    assert np.all(np.diff(run.real) <= 1e-9)


def test_goto_in_two_dimensions_from_a_moving_start():
    cfg = GameConfig.draw(3)
    env, rows, agent, percepts = single_agent_world(cfg, (-5.0, -5.0), (0.0, 20.0))
    model = agent.model
    # start moving the wrong way for a second
    wrong = Actions.of([Action(drive=(0.0, -100.0, 0.0))])
    for _ in range(5):
        env.step(wrong)
        agent.commanded(wrong)
    target = np.array([3.0, 4.0])
    percepts = env.step(Actions.none(1)).percepts  # the drive persists
    agent.commanded(Actions.none(1))
    for _ in range(50):
        pos, _ = sight(agent, percepts)
        acts = goto(model, pos[None], agent.vel[:1], target[None])
        percepts = env.step(acts).percepts
        agent.commanded(acts)
    assert np.linalg.norm(env.world.player_pos[0, :2] - target) < 0.05


def test_dribble_20_m_never_decelerates_and_never_touches_the_ball():
    cfg = GameConfig.draw(0)
    run = dribble_run(cfg, distance=20.0, d=1.0)
    assert run.distance >= 20.0
    assert run.max_slowdown == 0.0  # the agent's speed never drops from one step to the next
    assert run.min_gap > cfg.bodies.agent_radius + cfg.bodies.ball_radius  # never in contact
    assert len(run.kick_times) >= 15
    # between kicks the agent catches up: the ball is level again after the planned cycles
    assert np.allclose(np.diff(run.kick_times[2:]), np.diff(run.kick_times[2:])[0])


def test_meet_drive_puts_a_moving_agent_on_its_target_one_cycle_on():
    """Eq. (11) over one cycle, solved for the force: a running agent is on a target a few centimetres off
    its coast one percept cycle later, in the world, to the model's accuracy (eq. 11 holds to 0.2 mm,
    docs/physics.md; a noise-free agent's belief of itself adds less)."""
    cfg = GameConfig.draw(2)
    env, rows, agent, percepts = single_agent_world(cfg, (-5.0, -3.0), (20.0, 20.0))
    model = agent.model
    run = Actions.of([Action(drive=(100.0, 40.0, 0.0))])
    for _ in range(4):  # under way, at 1.2 m/s
        percepts = env.step(run).percepts
        agent.commanded(run)
    decay = 1 - math.exp(-model.cycle / model.tau_A)
    for k in range(6):
        pos, _ = sight(agent, percepts)
        coast = pos + model.tau_A * agent.vel[0] * decay  # where it would be one cycle on, the drive off
        target = coast + np.array([0.02 * (-1) ** k, 0.03])
        acts = Actions.drives(meet_drive(model, pos[None], agent.vel[:1], target[None]))
        assert np.linalg.norm(acts.drive[0]) < 100.0  # within reach of one cycle: the force is not capped
        percepts = env.step(acts).percepts
        agent.commanded(acts)
        assert np.linalg.norm(env.world.player_pos[0, :2] - target) < 1e-3


@pytest.mark.parametrize("seed", [0, 1])
def test_kick_to_meets_a_ball_rolling_away(seed):
    """A ball rolling away at 1 m/s, 1 m ahead: given the ball's velocity, kick_to runs to where it will be
    and kicks within 2 s (at top speed, 1.6 m/s, the agent closes the 0.65 m to the kicking spot in about
    1.2 s); taking the ball at rest, it comes to rest behind a ball that has rolled on, and kicks only
    once the ball has nearly stopped."""
    cycles = []
    for rolling in (True, False):
        cfg = GameConfig.draw(seed)
        env, rows, agent, percepts = single_agent_world(cfg, (-1.0, 0.0), (0.0, 0.0))
        env.world.set_ball((0.0, 0.0, cfg.bodies.ball_radius), (1.0, 0.0, 0.0))
        target = np.array([30.0, 0.0])
        for c in range(50):
            pos, ball = sight(agent, percepts)
            ball_vel = nan_to_zero(agent.ball.velocity)[:1] if rolling else None
            acts = kick_to(agent.model, pos[None], agent.vel[:1], ball[None], target[None], 30.0, 0.2, ball_vel)
            cycle = env.step(acts)
            percepts = cycle.percepts
            agent.commanded(acts)
            if cycle.kicked[0]:
                cycles.append(c)
                break
        else:
            cycles.append(None)
    assert cycles[0] is not None and cycles[0] * agent.model.cycle <= 2.0
    assert cycles[1] is None or cycles[1] > 2 * cycles[0]


def test_kick_to_a_target_with_the_power_for_its_distance():
    cfg = GameConfig.draw(5)
    env, rows, agent, percepts = single_agent_world(cfg, (-2.0, 1.0), (0.0, 0.0))  # in front of the ball
    model = agent.model
    target = np.array([-12.0, -8.0])
    distance = float(np.linalg.norm(target))
    for _ in range(100):
        pos, ball = sight(agent, percepts)
        # centre the ball in view (or turn 90 degrees to find it)
        k = percepts.objects.index("ball")
        turn = np.clip(percepts.vision[0, k, 1], -PAN_STEP_MAX, PAN_STEP_MAX) if percepts.seen[0, k] else PAN_STEP_MAX
        look = (float(turn), 0.0)
        acts = kick_to(model, pos[None], agent.vel[:1], ball[None], target[None], kick_power_for(model, distance))
        if acts.kick_mask[0]:
            assert np.all(acts.drive[0] == 0) and acts.kick[0, 1] == pytest.approx(kick_power_for(model, distance))
            env.step(acts)
            break
        acts = acts.merge(Actions.of([Action(pantilt=look)]))
        percepts = env.step(acts).percepts
        agent.commanded(acts)
    else:
        pytest.fail("the agent never kicked")
    for _ in range(100):
        env.step(Actions.none(1))
    rest = env.world.ball_pos[:2]
    # direction within the skill's 5 degree alignment, distance within a kick's travel while the
    # kick effector acts on a ball at the kicker's side (no noise here)
    angle = math.atan2(rest[1], rest[0]) - math.atan2(target[1], target[0])
    assert abs(angle) < math.radians(5)
    assert np.linalg.norm(rest) == pytest.approx(distance, rel=0.02)


def test_intercept_is_the_earliest_point_reached_in_time():
    model = MotionModel(ball_mass=0.43)
    pos, vel = np.array([[0.0, 0.0]]), np.zeros((1, 2))
    ball, ball_vel = np.array([[-10.0, 5.0]]), np.array([[6.0, 0.0]])
    point, when = intercept(model, pos, vel, ball, ball_vel)
    # the point is on the ball's path at that time, and the agent gets there no later
    on_path, _ = model.ball_state(when, ball, ball_vel, gravity=False)
    assert point == pytest.approx(on_path, abs=1e-9)
    assert model.time_to_reach(pos, vel, point)[0] <= when[0] + 1e-9
    # 0.05 s earlier the agent would be too late
    earlier, _ = model.ball_state(when - 0.05, ball, ball_vel, gravity=False)
    assert model.time_to_reach(pos, vel, earlier)[0] > when[0] - 0.05


def test_goto_command_is_full_force_far_away_and_zero_on_target():
    model = MotionModel(ball_mass=0.43)
    far = goto(model, np.zeros((1, 2)), np.zeros((1, 2)), np.array([[10.0, 0.0]]))
    assert far.drive_mask[0] and far.drive[0] == pytest.approx([100.0, 0.0, 0.0])
    here = goto_drive(model, np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)))
    assert here[0] == pytest.approx([0.0, 0.0, 0.0])
    # moving at top speed towards a target exactly a stop distance (eq. 40) away: coast
    v = model.v_AT
    coast = goto_drive(model, np.zeros((1, 2)), np.array([[v, 0.0]]), np.array([[model.stop_distance(v), 0.0]]))
    assert coast[0] == pytest.approx([0.0, 0.0, 0.0], abs=1e-9)
