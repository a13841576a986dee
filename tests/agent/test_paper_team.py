"""The layered team agent on the real world: it beams, shoots, passes by eq. (56), catches, listens."""

import dataclasses
import math

import numpy as np
import pytest

from decision.naive_bayes import GaussianNaiveBayes
from soccer.agent.chaser import Chasers
from soccer.agent.paper_team import DECIDE, PASS_MISS, PRESSED, STUCK, PaperTeam
from soccer.agent.teams import TwoTeams
from soccer.protocol.actions import Actions
from soccer.protocol.constants import Noise
from soccer.sim.config import GameConfig
from soccer.sim.game import Game
from soccer.sim.roster import Roster
from soccer.tools.match import classifier

R = 0.111


def game(left=3, right=1, noise=None):
    cfg = GameConfig.draw(0, field_size=(105.0, 68.0), ball_mass=0.43, noise=noise or Noise.off())
    return Game(cfg, Roster.full(left, right))


def place(g, players, ball, look=True):
    """Players (global x, y) and the ball placed, in PlayOn; with `look`, everyone looks at it (a
    noise-free agent's belief follows its camera from AgentState)."""
    w = g.world
    w.set_ball((0.0, -33.0, R))
    w.teleport(np.arange(len(players)), np.asarray(players, float), "test")
    w.set_ball((*ball, R))
    if look:
        rel = (np.asarray(ball) - np.asarray(players, float)) * w.team_sign[:, None]
        w.pan_tilt[:, 0] = np.arctan2(rel[:, 1], rel[:, 0])
    g.referee.set_mode("PlayOn")


def play(g, team, cycles, other=None):
    """Run the left team's policy (the right team idle) and note every intent."""
    left = np.flatnonzero(g.world.side == 0)
    p = g.percepts
    intents = []
    for _ in range(cycles):
        acts = team.act(p.take(left))
        intents.append(dict(team.intents))
        full = Actions.combine(g.n_agents, [(left, acts)])
        p = g.step(full).percepts
    return intents


def start(g, team):
    first = g.reset()
    team.act(first.take(np.flatnonzero(g.world.side == 0)))
    return first


def test_everyone_beams_to_the_formation_before_kick_off():
    g = game(11, 0)
    team = PaperTeam(np.random.default_rng(0), classifier("fnb"))
    first = g.reset()
    acts = team.act(first)
    assert acts.beam_mask.all() and (acts.beam[:, 0] <= 0).all()
    assert len({tuple(b) for b in acts.beam[:, :2].round(2)}) == 11  # a place each


def shots(players, ball, cycles):
    """The left team (its keeper and left_2) with the ball, the right team's right_1 idle: whether it
    shot within `cycles`, and the game."""
    g = game(2, 1)
    team = PaperTeam(np.random.default_rng(0), classifier("fnb"))
    start(g, team)
    place(g, players, ball)
    return any("shot" in i.values() for i in play(g, team, cycles)), g


@pytest.mark.parametrize(
    "players, ball",
    [
        ([[-50.0, 0.0], [40.0, 0.0], [0.0, 30.0]], (41.0, 0.0)),  # left_2 11.5 m out, the opponent far away
        # the keeper still in the middle of its line: a shot at the centre hits it, so a goal proves the aim
        # at the mouth's open part
        ([[-50.0, 0.0], [43.0, 1.0], [51.8, 0.0]], (44.0, 1.0)),  # left_2 8.5 m out
    ],
)
def test_with_a_chance_in_range_it_shoots_and_scores(players, ball):
    shot, g = shots(players, ball, 30)
    assert shot and g.score == (1, 0)


def test_from_beyond_a_full_kicks_roll_it_does_not_shoot():
    # 28.5 m out, the keeper on its line: a full kick stops at 26.7 m
    shot, _ = shots([[-50.0, 0.0], [23.0, 0.0], [51.8, 0.0]], (24.0, 0.0), 10)
    assert not shot


def pass_attributes(rng, n, lanes=False):
    """n uniform draws of the five attributes of a pass (n, 5), and with `lanes` the lane's two (n, 7)."""
    columns = [
        rng.uniform(0.4, 2, n),
        rng.uniform(2, 20, n),
        rng.uniform(2, 20, n),
        rng.uniform(0, math.pi, n),
        rng.uniform(0, math.pi, n),
    ]
    if lanes:
        columns += [rng.integers(0, 3, n), rng.uniform(0, 20, n)]
    return np.column_stack(columns)


def test_the_pass_goes_to_the_receiver_of_eq_56():
    """Two team-mates in sight and an opponent near the ball (so not free to run with it). A Gaussian
    classifier trained so that a pass is safe when the angle alpha at the ball between team-mate and
    opponent is wide makes eq. (56) choose the team-mate away from the opponent."""
    X = pass_attributes(np.random.default_rng(1), 600)
    gnb = GaussianNaiveBayes(5).fit(X, np.where(X[:, 4] > 0.3, "SUCCESS", "MISS"))
    g = game(4, 1)
    team = PaperTeam(np.random.default_rng(0), gnb)
    start(g, team)
    # the keeper at home; left_2 behind the ball at the halfway line; left_3 up the +y side, left_4
    # beside the opponent
    place(g, [[-50.0, 0.0], [-0.5, 0.0], [1.0, 9.0], [5.0, -2.5], [1.2, -1.0]], (0.0, 0.0))
    intents = play(g, team, 15)
    passes = [k for i in intents for k, v in i.items() if v == "pass"]
    assert passes and set(passes) == {1}
    assert g.world.ball_vel[1] > 0.5  # towards left_3


# the eq. (56) scene with the opponent a little further round, so that it stays in sight while the passer
# goes round the ball
ROUND_56 = [[-50.0, 0.0], [-0.5, 0.0], [1.0, 9.0], [5.0, -2.5], [1.4, -0.8]]


@pytest.mark.parametrize("seed", range(4))
def test_the_random_receiver_is_drawn_once_and_kept_while_the_passer_lines_up(seed):
    """The random team draws its receiver when it decides to pass and lines up to that one until it
    kicks (a draw every cycle would pass to whoever happened to be drawn when the kick came), in the
    eq. (56) scene, the opponent a little further round so that it stays in sight while the passer goes
    round the ball (out of sight, the passer would be free and run with the ball: a new decision)."""
    g = game(4, 1)
    team = PaperTeam(np.random.default_rng(seed), None)
    start(g, team)
    place(g, ROUND_56, (0.0, 0.0))
    aims = []
    for _ in range(40):
        play(g, team, 1)
        if 1 in team.passes:
            choice = team.passes[1]
            break
        aims += [team.aiming[1]] if 1 in team.aiming else []
    else:
        pytest.fail("no pass in 40 cycles")
    assert len(aims) >= 2 and len(set(aims)) == 1  # one receiver over the cycles it lined up
    assert team.wm.names[aims[0]] == choice.mates[choice.chosen]  # and the pass went to it


def eq_56_scene_pass(team, cycles=40):
    """In the eq. (56) scene of ROUND_56: the team-mate the team's left_2 passes to within `cycles`, or
    None, and every intent."""
    g = game(4, 1)
    start(g, team)
    place(g, ROUND_56, (0.0, 0.0))
    intents = []
    for _ in range(cycles):
        intents += play(g, team, 1)
        if 1 in team.passes:
            choice = team.passes[1]
            return choice.mates[choice.chosen], intents
    return None, intents


def test_a_random_receiver_at_the_classifiers_when_passes_when_it_would_to_whoever_is_drawn():
    """`receiver="random"`: the classifier decides whether to pass, chance decides to whom. In the
    eq. (56) scene the classifier (safe when alpha is wide) passes to left_3, always; drawn receivers
    over eight seeds include the one beside the opponent. With a classifier that finds no pass safe
    (only alpha beyond 3.1 rad is), it never passes but dribbles, where the random team (no classifier)
    passes."""
    X = pass_attributes(np.random.default_rng(1), 600)
    gnb = GaussianNaiveBayes(5).fit(X, np.where(X[:, 4] > 0.3, "SUCCESS", "MISS"))
    best = {eq_56_scene_pass(PaperTeam(np.random.default_rng(s), gnb))[0] for s in range(8)}
    drawn = {eq_56_scene_pass(PaperTeam(np.random.default_rng(s), gnb, receiver="random"))[0] for s in range(8)}
    assert best == {"left_3"}
    assert None not in drawn and "left_4" in drawn and len(drawn) >= 2
    unsafe = GaussianNaiveBayes(5).fit(X, np.where(X[:, 4] > 3.1, "SUCCESS", "MISS"))
    never, intents = eq_56_scene_pass(PaperTeam(np.random.default_rng(0), unsafe, receiver="random"))
    assert never is None and "dribble" in {v for i in intents for v in i.values()}
    assert eq_56_scene_pass(PaperTeam(np.random.default_rng(0), None))[0] is not None
    with pytest.raises(ValueError, match="receiver must be one of best, random, got 'worst'"):
        PaperTeam(np.random.default_rng(0), gnb, receiver="worst")


@pytest.mark.parametrize(
    "passer, opponent", [((-0.2, -0.33), (0.3, 1.0)), ((-0.5, -1.2), (1.0, 0.6)), ((-1.0, -1.0), (0.3, 1.0))]
)
def test_a_pressed_pass_goes_within_pass_miss_of_its_receiver(passer, opponent):
    """A passer beside the ball, off its line to the receiver, an opponent pressing (within PRESSED of
    the ball): it kicks only along a line that passes within PASS_MISS of the team-mate it chose (the
    random team's: the keeper at home or the one up the field). Before, a pressed player kicked at once
    within 100 degrees of the line: 4.7, 5.9 and 25 m wide in these scenes, and in matches half the passes
    went 10 degrees or more off."""
    assert np.hypot(*opponent) < PRESSED
    g = game(3, 1)
    team = PaperTeam(np.random.default_rng(0), None)
    start(g, team)
    place(g, [[-50.0, 0.0], passer, [15.0, 0.0], opponent], (0.0, 0.0))
    for _ in range(40):
        before = g.world.player_pos[:, :2].copy()
        play(g, team, 1)
        if 1 in team.passes:
            break
    else:
        pytest.fail("no pass in 40 cycles")
    choice = team.passes[1]
    receiver = before[int(choice.mates[choice.chosen].split("_")[1]) - 1]  # where he was at the kick
    u = g.world.ball_vel[:2] / np.linalg.norm(g.world.ball_vel[:2])
    off = receiver - g.world.ball_pos[:2]
    assert abs(u[0] * off[1] - u[1] * off[0]) < PASS_MISS and u @ off > 0


def test_one_player_decides_at_the_ball_the_other_takes_its_place():
    """Two team-mates within DECIDE of the ball, no opponent near: the nearer runs with it, the other
    leaves it to him (before, both went for it and the second ran alongside the dribbler)."""
    g = game(4, 1)
    team = PaperTeam(np.random.default_rng(0), None)
    start(g, team)
    place(g, [[-50.0, 0.0], [-0.6, 0.0], [-1.2, 0.8], [10.0, 15.0], [20.0, 5.0]], (0.0, 0.0))
    intents = play(g, team, 12)
    assert {k for i in intents for k in i} == {1}  # left_2 kicks, left_3 never
    gap = np.linalg.norm(g.world.player_pos[2, :2] - g.world.ball_pos[:2])
    assert gap > DECIDE  # left_3 is off to its place, not chasing the dribble


def test_a_player_held_off_the_ball_goes_straight_into_it_and_kicks():
    """A player that cannot get to the spot behind the ball it needs (held beside the ball, as an
    opponent on that spot pushing back holds it) makes for that spot for STUCK cycles, then drives
    straight into the ball and kicks it whenever in reach. In a match two players of both teams, each on
    the other's spot, stood so until the game ended: in PlayOn the referee never drops the ball."""
    g = game(2, 1)
    team = PaperTeam(np.random.default_rng(0), classifier("fnb"))
    start(g, team)
    held = np.array([[0.0, 0.42]])  # out of the kick's reach, 90 degrees off the ball's line to the goal
    place(g, [[-50.0, 0.0], held[0], [51.0, 0.0]], (0.0, 0.0), look=False)
    left = np.flatnonzero(g.world.side == 0)
    p, off, kicks = g.percepts, [], []
    for _ in range(STUCK + 6):
        acts = team.act(p.take(left))
        d = acts.drive[1, :2]  # the left team's frame is the field's; the ball lies straight down (-y)
        off.append(math.degrees(math.atan2(abs(d[0]), -d[1])) if d.any() else math.nan)
        kicks.append(bool(acts.kick_mask[1]))
        g.world.teleport(np.array([1]), held, "test")  # held: a kick in reach at the percept misses
        p = g.step(Actions.combine(g.n_agents, [(left, acts)])).percepts
    assert min(off[1:STUCK]) > 60.0 and not any(kicks[:STUCK])  # it sees the ball from cycle 1 on
    # then into the ball as it believes it (0.1 m off at 0.42 m is 14 degrees), kicking when in reach
    assert all(k or o < 15.0 for o, k in zip(off[STUCK:], kicks[STUCK:])) and any(kicks[STUCK:])


def test_a_classifier_of_the_lanes_passes_where_the_lane_is_clear():
    """A Gaussian classifier on the paper's five attributes and the two of the lane, trained so that a
    pass succeeds when no opponent stands in its lane: of two team-mates alike but for an opponent in
    the lane to one of them, eq. (56) chooses the other."""
    X = pass_attributes(np.random.default_rng(2), 800, lanes=True)
    gnb = GaussianNaiveBayes(7).fit(X, np.where(X[:, 5] == 0, "SUCCESS", "MISS"))
    g = game(4, 1)
    team = PaperTeam(np.random.default_rng(0), gnb)
    start(g, team)
    # left_2 behind the ball at the halfway line; ahead, left_3 up with the opponent in its lane (near the
    # ball, so not free to run with it), left_4 as far down
    place(g, [[-50.0, 0.0], [-0.5, 0.0], [6.0, 6.0], [6.0, -6.0], [2.0, 2.0]], (0.0, 0.0))
    choices = []
    for _ in range(15):
        play(g, team, 1)
        choices += team.passes.values()
    assert choices and all(c.mates[c.chosen] == "left_4" for c in choices)
    assert choices[0].lanes[choices[0].mates.index("left_3"), 0] == 1.0  # the opponent in left_3's lane
    assert g.world.ball_vel[1] < 0  # towards left_4


def test_the_keeper_catches_in_its_area():
    g = game(1, 1)
    team = PaperTeam(np.random.default_rng(0), classifier("fnb"))
    start(g, team)
    place(g, [[-50.0, 0.0], [0.0, 30.0]], (-47.0, 0.5))
    g.world.set_ball((-47.0, 0.5, R), (-3.0, 0.0, 0.0))
    catches = []
    catch = g.world.catch
    g.world.catch = lambda mask: catches.append(catch(mask)) or catches[-1]  # what the world made of it
    play(g, team, 10)
    assert any(c[0] for c in catches)


def test_an_agent_that_does_not_see_the_ball_takes_what_a_team_mate_says():
    g = game(2, 1, noise=Noise())
    team = PaperTeam(np.random.default_rng(0), classifier("fnb"))
    first = start(g, team)
    place(g, [[-20.0, 0.0], [-10.0, 5.0], [30.0, 30.0]], (-7.0, 5.0), look=False)  # left_2 faces it
    k = first.objects.index("ball")
    p = g.step(Actions.none(3)).percepts.take([0, 1])
    heard = []
    for _ in range(8):  # left_1 is made blind to the ball; left_2 sees it and says where it is
        vision, seen = p.vision.copy(), p.seen.copy()
        vision[0, k], seen[0, k] = np.nan, False
        blind = dataclasses.replace(p, vision=vision, seen=seen)
        p = g.step(Actions.combine(3, [([0, 1], team.act(blind))])).percepts.take([0, 1])
        heard.append(p.hear_message[0, 0])
    wm = team.wm
    assert not wm.ball_seen[0] and wm.ball.known[0]
    assert np.linalg.norm(wm.ball.position[0] - g.world.ball_pos[:2]) < 3.0
    assert any(m.startswith("b") for m in heard)


def test_bad_settings_are_refused():
    other = GaussianNaiveBayes(5).fit(np.arange(10.0).reshape(2, 5), ["a", "b"])
    with pytest.raises(ValueError, match="SUCCESS class"):
        PaperTeam(np.random.default_rng(0), other)
    with pytest.raises(ValueError, match="pass_threshold must be in \\[0, 1\\], got 2"):
        PaperTeam(np.random.default_rng(0), None, pass_threshold=2)
    g = game(1, 0)
    g.reset()
    with pytest.raises(ValueError, match="first percepts must carry GameInfo"):
        PaperTeam(np.random.default_rng(0)).act(g.step(Actions.none(1)).percepts)


def test_the_keeper_clears_the_ball_it_holds():
    """A keeper with the ball at rest in front of it in its area (where a catch puts it) kicks it away
    within 5 s, and never commands a catch with a kick (the catch would put the ball back)."""
    g = game(1, 1)
    team = PaperTeam(np.random.default_rng(0), classifier("fnb"))
    start(g, team)
    place(g, [[-51.95, -19.37], [0.0, 30.0]], (-51.6, -19.37))
    left = np.flatnonzero(g.world.side == 0)
    p = g.percepts
    for _ in range(25):
        acts = team.act(p.take(left))
        assert not (acts.catch & acts.kick_mask).any()
        p = g.step(Actions.combine(g.n_agents, [(left, acts)])).percepts
    assert np.linalg.norm(g.world.ball_pos[:2] - [-51.6, -19.37]) > 3.0


def _gnb(wide: bool):
    """A Gaussian classifier for which a pass is safe when the angle alpha at the ball between
    team-mate and opponent is wide (`wide`), or when it is narrow."""
    rng = np.random.default_rng(1)
    n = 600
    X = np.column_stack(
        [
            rng.uniform(0.4, 2, n),
            rng.uniform(2, 20, n),
            rng.uniform(2, 20, n),
            rng.uniform(0, math.pi, n),
            rng.uniform(0, math.pi, n),
        ]
    )
    return GaussianNaiveBayes(5).fit(X, np.where((X[:, 4] > 0.3) == wide, "SUCCESS", "MISS"))


@pytest.mark.parametrize("side", ["left", "right"])
def test_a_joint_stack_passes_each_team_in_its_frame_with_its_own_classifier(side):
    """The eq. (56) scene of the pass test, for either team (mirrored for the right), played by one
    stack for both teams. The passing team's classifier finds wide angles safe, the other team's
    narrow ones: the passer passes by its own, to the team-mate away from the opponent (held where it
    stands: the other team's keeper, played by the same stack, would leave for its goal)."""
    wide, narrow = _gnb(True), _gnb(False)
    scene = np.array([[-50.0, 0.0], [-0.5, 0.0], [1.0, 9.0], [5.0, -2.5], [1.2, -1.0]])
    if side == "left":
        g, joint = (
            game(4, 1),
            PaperTeam(np.random.default_rng(0), wide).join(PaperTeam(np.random.default_rng(5), narrow)),
        )
        players, passer, sign, opponent = scene, 1, 1.0, 4
    else:  # the same scene seen from the right: global (x, y) -> (-x, -y); the opponent comes first
        g, joint = (
            game(1, 4),
            PaperTeam(np.random.default_rng(0), narrow).join(PaperTeam(np.random.default_rng(5), wide)),
        )
        players, passer, sign, opponent = -scene[[4, 0, 1, 2, 3]], 2, -1.0, 0
    joint.act(g.reset())
    place(g, players, (0.0, 0.0))
    p = g.percepts
    passes, after = [], None
    for _ in range(15):
        acts = joint.act(p)
        passes += [k for k, v in joint.intents.items() if v == "pass"]
        p = g.step(acts).percepts
        g.world.teleport(np.array([opponent]), players[[opponent]], "test")  # it stands its ground
        if passes and after is None:
            after = g.world.ball_vel.copy()  # the pass's ball, before the receiver touches it
    assert passes and set(passes) == {passer}
    assert sign * after[1] > 0.5  # towards the team-mate at +9 m across, in its team's frame


def test_two_paper_teams_are_stepped_as_one_stack_and_others_are_not():
    fnb, rng = classifier("fnb"), np.random.default_rng(0)
    assert TwoTeams(PaperTeam(rng, fnb), PaperTeam(rng, None)).joint is not None
    assert TwoTeams(PaperTeam(rng, fnb), PaperTeam(rng, fnb, strategy="average")).joint is None
    assert TwoTeams(PaperTeam(rng, fnb), Chasers(rng)).joint is None
    assert TwoTeams(Chasers(rng), PaperTeam(rng, fnb)).joint is None
