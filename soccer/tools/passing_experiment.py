"""E3: pass evaluation (paper section 5.3-5.4, Table 5).

Every agent acts on its own percepts: it localizes (`Localizer`, started where it was placed), tracks the
ball (`BallTracker`), and uses the skills of section 3. All Table 1 noise is on.

Training episode (one 1 v 1 competition): the passer at the centre with the ball d_AB in [kick reach, 2]
m away, a team-mate d_TB in [2, 20] m from the ball, an opponent d_OB in [2, 20] m from it, the angle
between them seen from the ball alpha in [0, pi/6]; everybody looks at the play. The passer computes the
five attributes from its first percept, then gets behind the ball and passes to where it saw the
team-mate (`kick_to`, the power of `kick_power_for` to arrive at ARRIVAL_SPEED, 4 m/s, capped by a full
kick). Team-mate and opponent stand until their ball tracker sees the ball moving, then intercept
(`intercept`, `goto`). The label is
SUCCESS if the team-mate touches the ball first, MISS if the opponent does. A timeout (nobody touches
the ball within 10 s of the kick, or the ball leaves the field) is a MISS: the pass did not reach the
team-mate. An episode in which the passer does not kick within 8 s, or does not see both players
first, is drawn again.

Test episode: the ball at (-20, 0), the passer at x in [-22, -18], y in [kick reach, 2]; three
team-mates and four opponents uniformly in x in [-30, -10], y in [10, 30]. The strategy (FNB, GNB, the
learned FNB, or a random team-mate) picks the receiver by eq. (56) over the pairs the passer sees; the
pass is played as in training, the chosen receiver and the four opponents intercepting, the other
team-mates standing. SUCCESS if a team-mate touches the ball first. Every strategy plays every test
episode with the same placement and the same random numbers (common random numbers).

Variant (`marking`, beyond the paper): each opponent within that many metres of a team-mate drawn at random
instead of uniform in the region; at 4 m the random receiver succeeds as often as in the paper (docs/passing.md).
"""

from __future__ import annotations

import itertools
import math
import os
from dataclasses import dataclass

import numpy as np

from decision.learning import learn_partitions
from decision.naive_bayes import FuzzyNaiveBayes, GaussianNaiveBayes, NaiveBayes
from localization.geometry import polar_to_team

from ..agent.belief import Belief
from ..agent.localizer import Localizer, Localizers
from ..agent.passing import FEATURES, HAND_PARTITIONS, choose_receiver, pass_features
from ..agent.skills import goto_drive, intercept, kick_power_for, kick_to, look_at_ball
from ..protocol.actions import Actions
from ..protocol.constants import PAN_STEP_MAX
from ..protocol.percepts import Percepts
from ..seeding import stream
from ..sim.config import GameConfig
from ..sim.game import Game
from ..sim.roster import Roster
from .parallel import parallel_map

SUCCESS, MISS = "SUCCESS", "MISS"
CLASSES = (MISS, SUCCESS)
KICK_TIMEOUT = 8.0  # s for the passer to kick
PASS_TIMEOUT = 10.0  # s after the kick for somebody to touch the ball
ARRIVAL_SPEED = 4.0  # m/s the pass should still have at the team-mate (capped by full power)
MOVING = 1.0  # m/s: an interceptor sees the ball moving
PAPER_TABLE_5 = {"fnb": 80.8, "gnb": 79.6, "random": 56.6}
STRATEGIES = ("fnb", "gnb", "fnb_learned", "random")
TEST_BALL = np.array([-20.0, 0.0])  # where the ball lies in a test episode


@dataclass
class Outcome:
    label: str  # SUCCESS or MISS
    features: np.ndarray | None  # training: the pass's five attributes
    receiver: int | None  # test: the team-mate chosen (0-2)
    cycles: int


# ---------------------------------------------------------------------- one episode
_GAMES: dict = {}


def _game(seed: int, left: int, right: int) -> Game:
    """One game per process and roster, reused (reset) for every episode."""
    key = (seed, left, right)
    if key not in _GAMES:
        _GAMES[key] = Game(GameConfig.draw(seed, refereed=False), Roster.full(left, right))
    return _GAMES[key]


def _rows(objects, names):
    return np.array([objects.index(n) for n in names])


def _beliefs(first: Percepts, starts: np.ndarray, pan_tilt: np.ndarray, seed: int) -> Belief:
    """What every agent of an episode believes (`Belief`): each team localized by its own
    `Localizer` (its own random stream, started where the agents were put), the ball per agent."""
    side = np.array([int(g.side) for g in first.info])
    teams = [np.flatnonzero(side == s) for s in (0, 1)]
    groups = [
        (idx, Localizer(first.take(idx), stream(seed, "team", s), start=starts[idx], start_pan_tilt=pan_tilt[idx]))
        for s, idx in enumerate(teams)
        if len(idx)
    ]
    return Belief(first, Localizers(groups, len(first)))


def _place(game: Game, positions: np.ndarray, ball: np.ndarray, seed: int) -> tuple[Percepts, Belief]:
    """Reset the game with the noise of `seed`, place everybody (global x, y) looking at the ball,
    and return the percepts of the idle cycle after (with GameInfo), and the agents' beliefs, started
    where they were placed."""
    first = game.reset(seed=seed)
    w = game.world
    w.set_ball((0.0, -30.0, w.config.bodies.ball_radius))  # out of the way
    w.teleport(np.arange(len(positions)), positions, "experiment", told=False)  # the agents know where they were put
    w.set_ball((ball[0], ball[1], w.config.bodies.ball_radius))
    to_ball = (ball - positions) * w.team_sign[:, None]  # each agent's team frame
    w.pan_tilt[:, 0] = np.arctan2(to_ball[:, 1], to_ball[:, 0])
    w.pan_tilt[:, 1] = 0.0
    pan_tilt = w.pan_tilt.copy()
    p = game.step(Actions.none(game.n_agents)).percepts
    # the first percept carries GameInfo; later ones do not: hand the agents GameInfo with this one
    p = Percepts(**{**p.__dict__, "info": first.info})
    agents = _beliefs(p, positions * w.team_sign[:, None], pan_tilt, seed)
    agents.update(p)
    return p, agents


def _look_towards(game: Game, agents: Belief, p: Percepts, agent: int, point: np.ndarray) -> Percepts:
    """Turn `agent`'s camera towards a point (its team frame), 90 degrees a command and within the
    pan limits of +-180 degrees (so sometimes the long way round), the others looking at the ball;
    returns the percepts it then has."""
    n = game.n_agents
    for _ in range(4):
        to = point - agents.pos[agent]
        turn = math.atan2(to[1], to[0]) - agents.pan[agent]  # both in [-pi, pi]: no wrap across the limit
        if abs(turn) < math.radians(5.0):
            break
        pan = np.zeros((n, 2))
        pan[:, 0] = _look_at_ball(p, agents)
        pan[agent, 0] = np.clip(turn, -PAN_STEP_MAX, PAN_STEP_MAX)
        acts = Actions.from_dict(
            {
                "drive": np.zeros((n, 3)),
                "drive_mask": np.ones(n, bool),
                "pantilt": pan,
                "pantilt_mask": np.ones(n, bool),
            },
            n,
        )
        p = game.step(acts).percepts
        agents.commanded(acts)
        agents.update(p)
    return p


def _sight(p: Percepts, agents: Belief, agent: int, rows) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What `agent` has of the ball (its tracker, relative to where it believes it is) and of the
    players of `rows` (its vision: relative vectors, and whether seen)."""
    ball = agents.ball.position[agent] - agents.pos[agent]
    rel = polar_to_team(p.vision[agent, rows], agents.pan[agent], agents.tilt[agent])[:, :2]
    return ball, rel, p.seen[agent, rows]


def _look_at_ball(p: Percepts, agents: Belief) -> np.ndarray:
    """Pan commands (A,) that keep the ball in view (`skills.look_at_ball`, aimed at the tracked ball
    when it is out of sight)."""
    to = agents.ball.position - agents.pos
    believed = np.where(agents.ball.known, np.arctan2(to[:, 1], to[:, 0]), np.nan)
    turn, agents.sweep = look_at_ball(
        p.seen[:, agents.k_ball], p.vision[:, agents.k_ball, 1], agents.pan, believed, agents.sweep
    )
    return turn


def _play(
    game: Game,
    agents: Belief,
    p: Percepts,
    passer: int,
    receiver_rel: np.ndarray,
    runners: np.ndarray,
    mates: np.ndarray,
) -> tuple[str | None, int]:
    """Play the pass: the passer kicks towards where it saw the receiver (relative vector), `runners`
    intercept once they see the ball moving. Returns the label (None: no kick) and the cycles."""
    model = agents.model
    n = game.n_agents
    target = agents.pos[passer] + receiver_rel  # the passer's team frame
    ball0 = agents.ball.position[passer]
    power = float(kick_power_for(model, np.linalg.norm(target - ball0), ARRIVAL_SPEED))
    kicked_at, cycles = None, 0
    hl, hw = game.config.field.half_length, game.config.field.half_width
    while True:
        drive = np.zeros((n, 3))
        pan = np.zeros((n, 2))
        pan[:, 0] = _look_at_ball(p, agents)
        kick_mask = np.zeros(n, bool)
        kick = np.zeros((n, 2))
        if kicked_at is None:
            # near the ball, the relative vector it sees is far better than the difference of two
            # estimates (its own position jitters by centimetres from cycle to cycle)
            here = agents.pos[passer]
            if p.seen[passer, agents.k_ball]:
                ball_rel = polar_to_team(p.vision[passer, agents.k_ball], agents.pan[passer], agents.tilt[passer])[:2]
            else:
                ball_rel = agents.ball.position[passer] - here
            a = kick_to(model, np.zeros((1, 2)), agents.vel[passer][None], ball_rel[None], (target - here)[None], power)
            drive[passer], kick_mask[passer], kick[passer] = a.drive[0], a.kick_mask[0], a.kick[0]
        # the runners go for the ball once they see it move
        moving = runners[np.linalg.norm(np.nan_to_num(agents.ball.velocity[runners]), axis=1) > MOVING]
        if len(moving):
            point, _ = intercept(
                model,
                agents.pos[moving],
                agents.vel[moving],
                agents.ball.position[moving],
                agents.ball.velocity[moving],
            )
            drive[moving] = goto_drive(model, agents.pos[moving], agents.vel[moving], point)
        acts = Actions.from_dict(
            {
                "drive": drive,
                "drive_mask": np.ones(n, bool),
                "kick": kick,
                "kick_mask": kick_mask,
                "pantilt": pan,
                "pantilt_mask": np.ones(n, bool),
            },
            n,
        )
        cycle = game.step(acts)
        p = cycle.percepts
        cycles += 1
        if kicked_at is None and cycle.kicked[passer]:
            kicked_at = cycle.time
        if kicked_at is not None:
            first = [i for _, i in cycle.touches if i != passer]
            if first:
                return (SUCCESS if first[0] in mates else MISS), cycles
            b = game.ground_truth()["ball_pos"]
            if cycle.time - kicked_at > PASS_TIMEOUT or abs(b[0]) > hl or abs(b[1]) > hw:
                return MISS, cycles
        elif cycle.time > KICK_TIMEOUT:
            return None, cycles
        agents.commanded(acts)
        agents.update(p)


def training_episode(seed: int, index: int) -> Outcome:
    """One labelled 1 v 1 episode (the passer left_1, the team-mate left_2, the opponent right_1)."""
    game = _game(seed, 2, 1)
    rng = stream(seed, "e3-train", index)
    reach = game.config.bodies.kick_reach
    for attempt in range(100):  # until a pass is played
        d_ab, d_tb, d_ob = rng.uniform(reach, 2.0), rng.uniform(2.0, 20.0), rng.uniform(2.0, 20.0)
        a_b, a_t = rng.uniform(-math.pi, math.pi, 2)
        alpha = rng.uniform(0.0, math.pi / 6) * rng.choice([-1.0, 1.0])
        ball = d_ab * np.array([math.cos(a_b), math.sin(a_b)])
        mate = ball + d_tb * np.array([math.cos(a_t), math.sin(a_t)])
        opp = ball + d_ob * np.array([math.cos(a_t + alpha), math.sin(a_t + alpha)])
        pos = np.array([[0.0, 0.0], mate, opp])
        if min(np.linalg.norm(pos[1] - pos[2]), np.linalg.norm(mate - ball), np.linalg.norm(opp - ball)) < 1.0:
            continue
        episode_seed = int(stream(seed, "e3-train-noise", index, attempt).integers(2**62))
        p, agents = _place(game, pos, ball, episode_seed)
        p = _look_towards(game, agents, p, 0, (mate + opp) / 2)  # the passer looks at the play
        b, rel, seen = _sight(p, agents, 0, _rows(p.objects, ["left_2", "right_1"]))
        if not seen.all() or not agents.ball.known[0]:
            continue
        features = pass_features(b[None], rel[0][None, None], rel[1][None, None])[0, 0, 0]
        label, cycles = _play(game, agents, p, 0, rel[0], runners=np.array([1, 2]), mates={1})
        if label is not None:
            return Outcome(label, features, None, cycles)
    raise RuntimeError(f"no playable training episode {index} of seed {seed} in 100 placements")


def evaluation_episode(seed: int, index: int, strategies: dict, marking: float | None = None) -> dict:
    """One test episode played by every strategy, {name: Outcome}; `strategies` maps a name to a
    fitted classifier, or to None for a random team-mate. The placements are the paper's; with
    `marking` (m), each opponent stands instead within that distance of a team-mate drawn at random
    (uniform in the disc; the passer and team-mates where the paper's placement puts them)."""
    game = _game(seed, 4, 4)
    rng = stream(seed, "e3-test", index)
    ball = TEST_BALL

    def marked(others, attempt):
        others[3:] = _marking(others[:3], marking, stream(seed, "e3-marking", index, attempt))
        return others

    passer, others = draw_test_placement(rng, game.config.bodies.kick_reach, 7, None if marking is None else marked)
    pos = np.vstack([passer, others])  # left_1 passer, left_2-4 team-mates, right_1-4
    episode_seed = int(stream(seed, "e3-test-noise", index).integers(2**62))
    out = {}
    rows = None
    for name, model in strategies.items():
        p, agents = _place(game, pos, ball, episode_seed)
        p = _look_towards(game, agents, p, 0, others.mean(axis=0))  # the passer looks at the play
        if rows is None:
            rows = _rows(p.objects, [f"left_{u}" for u in (2, 3, 4)] + [f"right_{u}" for u in (1, 2, 3, 4)])
        b, rel, seen = _sight(p, agents, 0, rows)
        f = pass_features(b[None], rel[None, :3], rel[None, 3:])[0]  # (3, 4, 5)
        mate_ok, opp_ok = seen[:3], seen[3:]
        ok = np.isfinite(f).all(axis=-1)
        if not mate_ok.any():  # the passer sees no team-mate: no pass (as a miss)
            out[name] = Outcome(MISS, None, None, 0)
            continue
        if model is None:
            choice = int(stream(episode_seed, "e3-random").choice(np.flatnonzero(mate_ok)))
        else:
            prob = np.full((3, 4), 0.5)
            prob[ok] = model.predict_proba(f[ok])[:, list(model.classes_).index(SUCCESS)]
            choice = int(choose_receiver(prob[None], mate_ok[None], opp_ok[None])[0])
        label, cycles = _play(
            game, agents, p, 0, rel[choice], runners=np.array([1 + choice, 4, 5, 6, 7]), mates={1, 2, 3}
        )
        out[name] = Outcome(label or MISS, None, choice, cycles)  # no kick in time: the pass failed
    return out


def draw_test_placement(rng: np.random.Generator, reach: float, others: int, redraw=None):
    """The test episode's placement (the module's docstring): the passer (2,) at x in [-22, -18], y in
    [reach, 2], and `others` players (others, 2) uniform in x in [-30, -10], y in [10, 30], drawn again until
    everybody stands over 1 m from everybody else and the passer at least its reach (less 5 cm) from the
    ball at TEST_BALL. `redraw(others, attempt)`, if given, changes each attempt's others before the check."""
    for attempt in itertools.count():
        passer = np.array([rng.uniform(-22.0, -18.0), rng.uniform(reach, 2.0)])
        spots = np.column_stack([rng.uniform(-30.0, -10.0, others), rng.uniform(10.0, 30.0, others)])
        if redraw is not None:
            spots = redraw(spots, attempt)
        pos = np.vstack([passer, spots])
        gaps = np.linalg.norm(pos[:, None] - pos[None], axis=2) + np.eye(len(pos)) * 99
        if gaps.min() > 1.0 and np.linalg.norm(passer - TEST_BALL) > reach - 0.05:
            return passer, spots


def _marking(mates: np.ndarray, radius: float, rng: np.random.Generator) -> np.ndarray:
    """Four opponents (4, 2), each uniform in the disc of `radius` about a team-mate of `mates` (3, 2)
    drawn at random, within the paper's region of the test scenario (drawn again until it is)."""
    out = np.empty((4, 2))
    for k in range(4):
        while True:
            r, phi = radius * math.sqrt(rng.random()), rng.uniform(-math.pi, math.pi)
            out[k] = mates[rng.integers(len(mates))] + (r * math.cos(phi), r * math.sin(phi))
            if -30.0 <= out[k, 0] <= -10.0 and 10.0 <= out[k, 1] <= 30.0:
                break
    return out


# ---------------------------------------------------------------------- many episodes
def _training_chunk(args):
    seed, indices = args
    return [training_episode(seed, i) for i in indices]


def _test_chunk(args):
    seed, indices, saved, marking = args
    strategies = {k: None if v is None else NaiveBayes.load(v) for k, v in saved.items()}
    return [evaluation_episode(seed, i, strategies, marking) for i in indices]


def _map(fn, seed, n, workers, extra=(), on=None):
    """fn over n episodes in chunks (4 per worker), on `workers` processes of this machine or the
    backend `on` (`soccer.tools.parallel`); results in episode order."""
    workers = on.workers if on is not None else workers
    chunks = [list(range(k, n, workers * 4)) for k in range(min(n, workers * 4))]
    results = parallel_map(fn, [(seed, c, *extra) for c in chunks], workers, on)
    out = [None] * n
    for c, r in zip(chunks, results):
        for i, v in zip(c, r):
            out[i] = v
    return out


def training_set(n: int, seed: int = 0, workers: int | None = None, on=None) -> tuple[np.ndarray, np.ndarray]:
    """Features (n, 5) and labels (n,) of n training episodes."""
    outcomes = _map(_training_chunk, seed, n, workers or os.cpu_count() or 1, on=on)
    return np.array([o.features for o in outcomes]), np.array([o.label for o in outcomes])


def wilson(successes: int, n: int, z: float = 1.959963984540054) -> list[float]:
    """The Wilson score 95 % interval of a rate."""
    if n == 0:
        return [0.0, 1.0]
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return [centre - half, centre + half]


def paired_difference(a: np.ndarray, b: np.ndarray, z: float = 1.959963984540054) -> dict:
    """The difference in success rate (percentage points) of two strategies on the same episodes
    (a, b: (n,) bool), with a 95 % interval from the normal approximation to the paired differences
    (each in {-1, 0, 1}; common random numbers make them far less spread than two independent rates)."""
    d = np.asarray(a, float) - np.asarray(b, float)
    half = z * d.std(ddof=1) / math.sqrt(len(d)) if len(d) > 1 else math.inf
    return {"difference": 100.0 * d.mean(), "ci": [100.0 * (d.mean() - half), 100.0 * (d.mean() + half)]}


def evaluate(
    strategies: dict, n_test: int, seed: int = 0, workers: int | None = None, on=None, marking: float | None = None
) -> dict:
    """Play the test episodes with every strategy ({name: classifier or None for random}), the
    opponents marking within `marking` m if given (`evaluation_episode`); {name: (n_test,) bool,
    SUCCESS per episode}."""
    saved = {k: None if m is None else m.to_json() for k, m in strategies.items()}
    outcomes = _map(_test_chunk, seed, n_test, workers or os.cpu_count() or 1, (saved, marking), on)
    return {k: np.array([o[k].label == SUCCESS for o in outcomes]) for k in strategies}


def passing_experiment(
    n_train: int = 1000,
    n_test: int = 500,
    seed: int = 0,
    workers: int | None = None,
    training: tuple[np.ndarray, np.ndarray] | None = None,
    progress=None,
    on=None,
    marking: float | None = None,
) -> dict:
    """Table 5: train FNB, GNB and the learned FNB on the same episodes, then play the test episodes
    with every strategy, the episodes on `workers` processes here or the backend `on`
    (`soccer.tools.parallel`); with `marking`, the test scenario's opponents each within that many metres
    of a team-mate (`evaluation_episode`). `training` (features, labels) reuses saved training episodes."""
    workers = on.workers if on is not None else workers or os.cpu_count() or 1
    if training is None:
        if progress:
            progress(f"{n_train} training episodes on {workers} workers")
        X, y = training_set(n_train, seed, workers, on)
    else:
        X, y = training
    models = {"fnb": FuzzyNaiveBayes(HAND_PARTITIONS).fit(X, y), "gnb": GaussianNaiveBayes(len(FEATURES)).fit(X, y)}
    if progress:
        progress("learning the fuzzy sets")
    learned, _, record = learn_partitions(X, y, HAND_PARTITIONS, stream(seed, "e3-folds"))
    models["fnb_learned"] = FuzzyNaiveBayes(learned).fit(X, y)
    if progress:
        progress(f"{n_test} test episodes x {len(STRATEGIES)} strategies")
    success = evaluate({**models, "random": None}, n_test, seed, workers, on, marking)
    result: dict = {}
    for s in STRATEGIES:
        wins = int(success[s].sum())
        result[s] = {"success": 100.0 * wins / n_test, "ci": [100.0 * v for v in wilson(wins, n_test)], "wins": wins}
        if s in PAPER_TABLE_5:
            result[s]["paper"] = PAPER_TABLE_5[s]
    result["differences"] = {
        f"{a}-{b}": paired_difference(success[a], success[b])
        for a, b in (("fnb", "random"), ("gnb", "random"), ("fnb", "gnb"), ("fnb_learned", "fnb"))
    }
    result["n_train"], result["n_test"], result["seed"], result["marking"] = len(X), n_test, seed, marking
    result["train_success_share"] = float(np.mean(y == SUCCESS))
    result["models"] = {k: m.to_json() for k, m in models.items()}
    result["learned_partitions"] = [p.as_dict() for p in learned]
    result["learning"] = record
    result["training"] = (X, y)
    return result


def save_episodes(path, X: np.ndarray, y: np.ndarray, seed: int) -> None:
    """Training episodes as Parquet: one row per episode, the five attributes and the label."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from .files import write_file

    table = pa.table({**{f: X[:, i] for i, f in enumerate(FEATURES)}, "label": y.tolist()})
    table = table.replace_schema_metadata({"soccer3d_e3": f'{{"seed": {seed}}}'})
    write_file(path, lambda tmp: pq.write_table(table, tmp), "episodes")


def load_episodes(path) -> tuple[np.ndarray, np.ndarray]:
    """Features (n, 5) and labels (n,) of saved training episodes."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowInvalid) as e:
        raise ValueError(f"{path} is not a Parquet file of training episodes: {e}") from None
    missing = [c for c in (*FEATURES, "label") if c not in table.column_names]
    if missing:
        raise ValueError(f"{path} lacks the columns {missing}; episodes have {[*FEATURES, 'label']}")
    y = np.array(table.column("label").to_pylist())
    if not set(y.tolist()) <= set(CLASSES):
        raise ValueError(f"{path}: labels must be {CLASSES}, got {sorted(set(y.tolist()))}")
    return np.column_stack([table.column(f).to_numpy() for f in FEATURES]), y


def passing_table(result: dict) -> str:
    """Table 5 as text, beside the paper's numbers, from `passing_experiment`'s result."""
    lines = []
    lines.append(
        f"Table 5: successful passes (%) of {result['n_test']} test episodes, trained on {result['n_train']} "
        f"(seed {result['seed']})"
        + ("" if result.get("marking") is None else f"; each opponent within {result['marking']:g} m of a team-mate")
    )
    lines.append(f"{'strategy':12s} {'SUCCESS':>8s} {'95 % interval':>16s} {'MISS':>6s} {'paper':>6s}")
    for s in STRATEGIES:
        r = result[s]
        paper = f"{r['paper']:6.1f}" if "paper" in r else f"{'-':>6s}"
        lines.append(
            f"{s:12s} {r['success']:8.1f} {r['ci'][0]:7.1f} - {r['ci'][1]:5.1f} {100 - r['success']:6.1f} {paper}"
        )
    return "\n".join(lines)
