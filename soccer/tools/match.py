"""Headless matches between team policies: the paper's agents with either classifier, the random
passer, the scripted chasers, or a user's own class. The game engine steps all agents at once; a
match can log its trajectories and the referee's events (Parquet) and record the game, every
agent's particle cloud and its localization error (rerun).

A policy is named by POLICY: `fnb` / `gnb` (the layered agent, `soccer.agent.paper_team.PaperTeam`, passing
with the shipped Fuzzy or Gaussian Naive Bayes of E3; `fnb_learned` with E3's learnt fuzzy sets),
`fnb_match` / `gnb_match` / `fnb_match_learned` (the same, trained on passes harvested from matches),
`random` (the same agent passing to a random team-mate whenever it would pass or dribble under pressure),
`random@NAME` (passing when the shipped classifier NAME would, to a random team-mate: NAME's choice of
when, chance's of whom), `chaser` (every player runs at the ball and kicks it towards the goal), or
`FILE.py:Class`: a class in a file of yours, built as `Class(rng)` with
its own random stream, whose `act(percepts) -> Actions` plays one team (see `soccer.agent.teams`).
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import os
import sys
import time
import traceback
from collections.abc import Callable
from importlib import resources
from pathlib import Path

import numpy as np

from decision.naive_bayes import NaiveBayes

from ..agent.chaser import Chasers
from ..agent.motion import MotionModel
from ..agent.paper_team import PASS_THRESHOLD, PaperTeam
from ..agent.teams import Policy, PolicyError, TwoTeams
from ..compiled import load as load_kernels
from ..protocol.side import Side
from ..seeding import stream
from ..sim.config import GameConfig
from ..sim.game import Cycle, Game
from ..sim.roster import Roster
from ..sim.world import PhysicsError
from .files import finish_all, stop_requested, stops_deferred
from .trajectory import TrajectoryWriter

# the shipped pass classifiers (soccer/agent/data/NAME.json): E3's, trained on its placed episodes, and
# those trained on passes harvested from matches (`make models` writes both kinds)
CLASSIFIERS = (
    "fnb",
    "gnb",
    "fnb_learned",
    "fnb_match",
    "gnb_match",
    "fnb_match_learned",
    "fnb_match_lanes",
    "gnb_match_lanes",
    "fnb_match_learned_lanes",
)
POLICIES = (*CLASSIFIERS, "random", "chaser")
# the least P(SUCCESS) of a pass the agents play: E3's classifiers learnt from passes 90 % of which arrive and
# pass at the paper's 0.8; those learnt from matches (69 % arrive) score lower, and pass at the score above which
# 80 % of the harvest's passes arrived (cross-validated by pairs of seeds; docs/passing.md)
MATCH_PASS_THRESHOLD = 0.55


def classifier(name: str) -> NaiveBayes:
    """A shipped pass classifier (one of CLASSIFIERS): soccer/agent/data/NAME.json."""
    if name not in CLASSIFIERS:
        raise ValueError(f"no shipped classifier {name!r}; there are {', '.join(CLASSIFIERS)}")
    text = resources.files("soccer.agent").joinpath("data", f"{name}.json").read_text()
    return NaiveBayes.load(text)


def _where(e: BaseException, path: str) -> str:
    """`FILE:LINE: ` of the deepest frame of `e`'s traceback in the file at `path`, or `FILE: `."""
    lines = [
        f.lineno for f in traceback.extract_tb(e.__traceback__) if Path(f.filename).resolve() == Path(path).resolve()
    ]
    if isinstance(e, SyntaxError) and e.lineno is not None:
        lines.append(e.lineno)
    return f"{path}:{lines[-1]}: " if lines else f"{path}: "


def make_policy(spec: str, rng: np.random.Generator) -> Policy:
    """The policy POLICY names (see the module's docstring), with its random stream. A file that
    cannot be loaded, or a class that cannot be built, raises ValueError naming FILE:LINE and the error
    (the original exception is the cause)."""
    receiver, sep, when = spec.partition("@")
    if sep and receiver == "random":
        if when not in CLASSIFIERS:
            raise ValueError(f"policy {spec!r}: random@NAME passes when NAME would, one of {', '.join(CLASSIFIERS)}")
        spec = when
    else:
        receiver = "best"
    if spec in CLASSIFIERS:
        threshold = MATCH_PASS_THRESHOLD if "_match" in spec else PASS_THRESHOLD
        return PaperTeam(rng, classifier(spec), pass_threshold=threshold, receiver=receiver)
    if spec == "random":
        return PaperTeam(rng, None)
    if spec == "chaser":
        return Chasers(rng, chasers=11)
    path, sep, name = spec.rpartition(":")
    if not sep or not path.endswith(".py"):
        raise ValueError(f"a policy is one of {', '.join(POLICIES)}, random@NAME or FILE.py:Class, got {spec!r}")
    if not Path(path).is_file():
        raise ValueError(f"policy {spec!r}: no such file {path}")
    module_spec = importlib.util.spec_from_file_location(f"soccer3d_policy_{Path(path).stem}", path)
    module = importlib.util.module_from_spec(module_spec)
    try:
        module_spec.loader.exec_module(module)
    except KeyboardInterrupt:
        raise
    except BaseException as e:  # SystemExit too: loading a policy cannot end the command
        what = e.msg if isinstance(e, SyntaxError) else str(e)
        raise ValueError(f"policy {spec!r} cannot be loaded: {_where(e, path)}{type(e).__name__}: {what}") from e
    cls = getattr(module, name, None)
    if cls is None or not callable(getattr(cls, "act", None)):
        raise ValueError(f"policy {spec!r}: {path} has no class {name!r} with an act(percepts) method")
    try:
        return cls(rng)
    except KeyboardInterrupt:
        raise
    except BaseException as e:
        raise ValueError(
            f"policy {spec!r} cannot be built as {name}(rng): {_where(e, path)}{type(e).__name__}: {e}"
        ) from e


def match_config(half: float, base: GameConfig, halves: int = 2) -> GameConfig:
    """A game of `halves` halves of `half` game seconds each."""
    if not (math.isfinite(half) and half > 0):
        raise ValueError(f"a half must last a positive number of seconds, got {half}")
    timing = dataclasses.replace(base.timing, half_time_s=float(half), halves=int(halves))
    return dataclasses.replace(base, timing=timing)


def build_teams(config: GameConfig, left: str, right: str) -> TwoTeams:
    """The two policies POLICY names, each with its random stream of the game's seed, as one game's
    (`TwoTeams`); ValueError or `PolicyError` if either cannot be loaded, built or joined."""
    return TwoTeams(
        make_policy(left, stream(config.seed, "team", 0)),
        make_policy(right, stream(config.seed, "team", 1)),
        names=(left, right),
    )


def run_match(
    config: GameConfig,
    left: str = "fnb",
    right: str = "gnb",
    players: int = 11,
    log: str | Path | None = None,
    rrd: str | Path | None = None,
    progress: bool = True,
    on_cycle: Callable[[Cycle], None] | None = None,
    teams: TwoTeams | None = None,
    live: int | None = None,
) -> dict:
    """Play `left` against `right` (POLICY names), `players` a side, to GameOver; log every step to
    `log` and record the game and every agent's particle cloud to `rrd`, if given; `on_cycle` sees
    every `Cycle`. `teams`: the two policies already built by `build_teams` (else built here); `live`: a
    port where rerun viewers watch the recording as it is made (`recording.live_url`). A summary."""
    teams = teams if teams is not None else build_teams(config, left, right)
    result = play(Game(config, Roster.full(players, players)), teams, log, progress, rrd, on_cycle, live)
    result["left"], result["right"] = left, right
    return result


def _record(recording, game: Game, teams, clouds: bool = True) -> None:
    """One frame of the recording: the truth, and (with `clouds`) those of the policies that localize."""
    w = game.world
    t = w.time
    if recording.frames == 0:
        recording.name_players(game.names, game.sides)
    recording.game(t, w.player_pos, game.sides, w.ball_pos, game.playmode, game.score, game_time=game.game_time)
    if not clouds:
        return
    balls = dict((int(i[0]), b) for i, b in teams.ball_beliefs() if len(i))
    for idx, loc in teams.localizers():
        e, f = loc.estimate(), loc.filter
        sign = w.team_sign[idx]
        recording.localization(
            t,
            "agents",
            [game.names[i] for i in idx],
            f.particles,
            f.weights,
            e.mean[:, :2],
            e.cov,
            w.player_pos[idx, :2] * sign[:, None],
            sign,
            ids=idx,
            ball=balls.get(int(idx[0])),
            game_time=game.game_time,
        )


def localization_errors(game: Game, teams) -> np.ndarray:
    """The distance (A,) between every localizing agent's estimate and where it is (NaN for the others)."""
    w = game.world
    out = np.full(game.n_agents, np.nan)
    for idx, loc in teams.localizers():
        truth = w.player_pos[idx, :2] * w.team_sign[idx, None]
        out[idx] = np.linalg.norm(loc.position - truth, axis=1)
    return out


class Tally:
    """Possession, passes and shots of both teams, from every cycle's touches and kicks.

    Possession: the share of PlayOn cycles in which a team touched the ball last. A pass is tried when
    a policy commands a kick it declares a pass (its `intents`) and the world carries the kick out; it
    is completed when the next other player to touch the ball is a team-mate. A shot is any player's
    kick, whatever its policy, after which the ball rolling freely (eq. 29) would cross the opponent
    goal line between the posts: judged on the ball's velocity once the kick's force has acted."""

    def __init__(self, sides: np.ndarray, ball: MotionModel, half_length: float, goal_width: float) -> None:
        self.side = sides
        self.ball, self.goal_x, self.post = ball, half_length, goal_width / 2
        self.last = None  # the last player to touch the ball
        self.pending = None  # (passer) of a pass in flight
        self.kicking: set[int] = set()  # kicks whose force still acts: judged as shots when it is spent
        self.cycles = np.zeros(2)
        self.passes, self.completed, self.shots = np.zeros(2, int), np.zeros(2, int), np.zeros(2, int)

    def cycle(self, cycle: Cycle, intents: dict[int, str], ball_pos: np.ndarray, ball_vel: np.ndarray) -> None:
        """Count one cycle (`intents`: what the policies declared of the commands of this cycle;
        the ball's state at its end)."""
        for _, player in cycle.touches:
            if self.pending is not None and player != self.pending:
                self.completed[self.side[self.pending]] += self.side[player] == self.side[self.pending]
                self.pending = None
            self.last = player
        for player in np.flatnonzero(cycle.kicked):
            if intents.get(int(player)) == "pass":
                self.passes[self.side[player]] += 1
                self.pending = int(player)
        self.kicking |= {int(k) for k in np.flatnonzero(cycle.kicked)}
        for player in [k for k in self.kicking if not cycle.kicking[k]]:
            self.kicking.discard(player)
            self.shots[self.side[player]] += self._on_target(self.side[player], ball_pos, ball_vel)
        if cycle.playmode == "PlayOn" and self.last is not None:
            self.cycles[self.side[self.last]] += 1

    def _on_target(self, side: int, pos: np.ndarray, vel: np.ndarray) -> bool:
        """The ball at `pos` moving at `vel` (global) heads into the goal that `side` attacks."""
        line = self.goal_x * Side(side).sign
        rest = self.ball.rest_point(pos[:2], vel[:2])
        if (line - pos[0]) * (rest[0] - line) <= 0:  # it stops short of the line, or moves away from it
            return False
        y = pos[1] + (rest[1] - pos[1]) * (line - pos[0]) / (rest[0] - pos[0])
        return abs(y) < self.post

    def summary(self) -> dict:
        total = self.cycles.sum()
        return {
            "possession": (self.cycles / total).tolist() if total else [None, None],
            "passes_tried": self.passes.tolist(),
            "passes_completed": self.completed.tolist(),
            "shots": self.shots.tolist(),
        }


def _progress(game: Game, width: int = 30) -> str:
    done = game.game_time / game.referee.duration
    bar = "#" * int(round(done * width))
    return f"  [{bar:{width}s}] {game.game_time:5.0f} / {game.referee.duration:.0f} s   {game.score[0]}:{game.score[1]}"


def play(
    game: Game,
    teams: TwoTeams,
    out: str | Path | None = None,
    progress: bool = True,
    rrd: str | Path | None = None,
    on_cycle: Callable[[Cycle], None] | None = None,
    live: int | None = None,
) -> dict:
    """Play `game` to GameOver with two team policies (`TwoTeams`); `on_cycle` sees every `Cycle`; the
    recording goes to `rrd` and, with `live` (a port), to the rerun viewers that connect there.
    Ctrl-C, SIGTERM, a failure of the physics or of a policy (`PolicyError`) stops it with the log and
    the recording valid and marked incomplete (`stopped` says why, `failed` names physics or policy);
    any other error too, and is raised on."""
    config = game.config
    start = time.perf_counter()
    log = TrajectoryWriter(out, game.world.body_names, config.constants()) if out is not None else None
    recording = None
    if rrd is not None or live is not None:
        from .recording import Recording, live_url  # rerun loads only for a recorded match (0.8 s of a start)

        try:
            recording = Recording(rrd, config.field, *config.field.landmarks(), live=live)
            if live is not None and progress:
                print(f"live: rerun --connect {live_url(live)}", file=sys.stderr)
        except BaseException:
            if log is not None:
                log.abort()
            raise
    game.recorder = log
    complete, stopped, failed = False, None, None
    errors = []
    tally = Tally(
        game.sides,
        MotionModel(config.ball_mass, config.coefficients),
        config.field.half_length,
        config.field.goal_width,
    )
    try:
        with stops_deferred():
            load_kernels()
        percepts = game.reset()
        next_report = 0.1
        while not game.game_over:
            actions = teams.act(percepts)
            # the beliefs now hold this percept, which shows the world as it is: score and record them
            errors.append(localization_errors(game, teams))
            if recording is not None:
                _record(recording, game, teams)
            cycle = game.step(actions)
            percepts = cycle.percepts
            truth = game.ground_truth()
            tally.cycle(cycle, teams.intents, truth["ball_pos"], truth["ball_vel"])
            if on_cycle is not None:
                on_cycle(cycle)
            if stop_requested() is not None:  # a stop whose exception the code it landed in dropped
                raise KeyboardInterrupt(stop_requested())
            if progress and game.game_time >= next_report * game.referee.duration:
                print(_progress(game), file=sys.stderr)
                next_report += 0.1
        if recording is not None:  # how the game ended (no agent has seen it)
            _record(recording, game, teams, clouds=False)
        complete = True
    except KeyboardInterrupt as e:
        stopped = str(e) or "interrupted"
    except BaseException as e:
        if stop_requested() is not None:  # Ctrl-C or SIGTERM, which the code it landed in turned into e
            stopped = stop_requested()
        elif isinstance(e, PhysicsError):
            stopped, failed = str(e), "physics"
        elif isinstance(e, PolicyError):
            stopped, failed = str(e), "policy"
            if os.environ.get("SOCCER3D_DEBUG") == "1":
                traceback.print_exception(e, file=sys.stderr)
        else:  # any other error: the files keep what was played, then it goes on
            stopped = repr(e)
            raise
    finally:
        game.recorder = None
        closers = (
            []
            if log is None
            else [
                lambda: log.close(complete=complete, events=[e.as_dict() for e in game.referee.events], error=stopped)
            ]
        )
        if recording is not None:
            closers.append(recording.close)
        finish_all(*closers)
    if stopped is not None and progress and failed != "policy":  # the command reports a policy's failure
        print(f"stopped: {stopped}; the log keeps what was played", file=sys.stderr)
    wall = time.perf_counter() - start
    w = game.world
    errors = np.array(errors) if errors else np.full((0, game.n_agents), np.nan)
    members = teams.members if teams.members is not None else (np.arange(0),) * 2  # stopped before its first cycle
    per_team = [errors[:, idx] for idx in members]
    return {
        "complete": complete,
        "stopped": stopped,
        "failed": failed,
        "score": list(game.score),
        "game_time": game.game_time,
        "sim_time": w.time,
        "wall_seconds": wall,
        "sim_seconds_per_wall_second": w.time / wall if wall > 0 else None,
        **tally.summary(),
        "localization_error_median": [float(np.nanmedian(e)) if np.isfinite(e).any() else None for e in per_team],
        "ball_final": w.ball_pos.tolist(),
        "log": None if out is None else str(out),
        "log_rows": 0 if log is None else log.rows,
        "recording": None if recording is None or recording.path is None else str(recording.path),
        "playmode": game.playmode,
        "events": len(game.referee.events),
        "seed": config.seed,
        "field": [config.field.length, config.field.width],
        "ball_mass": config.ball_mass,
    }


def match_summary(result: dict) -> str:
    """A match's result as the lines `soccer match` prints: the score, each team's possession, passes,
    shots and localization error, the speed, and the files written."""
    pos, err = result["possession"], result["localization_error_median"]
    lines = [
        f"{result['left']} {result['score'][0]} : {result['score'][1]} {result['right']}"
        + ("" if result["complete"] else f"  (stopped: {result['stopped']})")
    ]
    for k, name in enumerate((result["left"], result["right"])):
        share = "-" if pos[k] is None else f"{100 * pos[k]:.0f} %"
        lines.append(
            f"  {name:8s} possession {share}, passes {result['passes_completed'][k]}/"
            f"{result['passes_tried'][k]} completed, shots {result['shots'][k]}, localization error "
            f"{'-' if err[k] is None else f'{err[k]:.3f} m'} (median)"
        )
    lines.append(
        f"  {result['game_time']:g} s of game in {result['wall_seconds']:.1f} s "
        f"({result['sim_seconds_per_wall_second']:.0f} x real time)"
    )
    lines += [f"  {what}: {result[what]}" for what in ("log", "recording") if result[what]]
    return "\n".join(lines)
