"""A single-agent Gymnasium environment: one player learns, the others are played by named policies
(install the `rl` extra).

`SoloEnv`: the learner is `left_1`; its `teammates` (`left_2` ...) are played by the policy `mates`, the
opponents (`right_1` ...) by `opponents`, each a policy of `soccer match` (`chaser`, `fnb`, `random`, ...,
or FILE.py:Class). The learner observes in the numeric form of `soccer.numeric` (a float32 box) and acts
with its action vector scaled to [-1, 1], as learning libraries prefer: -1 and 1 are the ends of
`numeric.action_bounds`, so the zero action sends nothing and an `.on` flag sends its command above 0.

Rewards (`reward`, REWARDS; every step's `info["rewards"]` holds all four): the learner's "goal" (the
default), "progress" and "possession" of `soccer.rewards` (possession: its team touched the ball last, the
learner itself when it plays alone), and
- "pass": the outcome of the learner's pass, as E3 judges one: after the learner has touched the ball, the
  first touch by another player gives +1 if a team-mate's and -1 if an opponent's; -1 also when the ball
  leaves play (a goal for the learner's team excepted) or an opponent touches it before the learner does.

An episode terminates at GameOver and, with the "pass" start, when its pass is decided (the "pass"
reward is not 0); it is truncated after `max_cycles` steps. It starts (`start`, STARTS):
- "kickoff": at the kick-off;
- "at_ball": in play, the ball at a point drawn in the middle of the field (|x| <= 20 m, |y| <= 15 m), the
  learner 1 m behind it (on the side of its own goal) and every other player 3-8 m from the ball in a drawn
  direction;
- "pass": in play, E3's test placement (`soccer experiment passing`): the ball at (-20, 0), the learner
  within 2 m of it (x in [-22, -18], y in [kick reach, 2]), its team-mates and the opponents uniformly in x in
  [-30, -10], y in [10, 30], 1 m or more apart, everybody looking at the ball; it needs a team-mate.
Every draw comes from the episode's seed.

Registered (importing this module registers them; `gymnasium.make("soccer.gym_env:soccer3d/OneVsOne-v0")`
imports it itself):
- `soccer3d/OneVsOne-v0`: against one `chaser`, 60 s (300 cycles);
- `soccer3d/Striker-v0`: against a lone keeper of the paper's agent (`fnb` with one player guards its goal
  and catches), 60 s;
- `soccer3d/OneVsOneAtBall-v0`: against one `chaser`, starting "at_ball", 60 s;
- `soccer3d/Pass-v0`: E3's test scenario, the learner the passer: three team-mates and four opponents of
  the paper's agent (`fnb`), starting "pass" with the "pass" reward, 20 s (100 cycles).

Rendering: `render_mode="rgb_array"` draws the field from above; `render_mode="rerun"` records every episode as
it is played to RECORDINGS/episode_<k>.rrd (the game's entities of `soccer match --rrd`), RECORDINGS being
`recordings=DIR` or else a fresh temporary folder (`env.recordings` names it).
"""

from __future__ import annotations

import gymnasium
import numpy as np
from gymnasium import spaces

from . import numeric, rewards
from .episode import Episode
from .protocol.actions import Actions
from .seeding import stream
from .sim.config import GameConfig
from .sim.game import Game
from .sim.roster import Roster

REWARDS = (*rewards.REWARDS, "pass")
STARTS = ("kickoff", "at_ball", "pass")


class SoloEnv(gymnasium.Env):
    """`left_1` learns with `teammates` players of the policy `mates` against `players` of the policy
    `opponents` (policy names of `soccer match`) in the game of `config` (default: the game drawn from
    `seed`); see the module's docstring."""

    metadata = {"render_modes": ["rgb_array", "rerun"], "render_fps": 5}

    def __init__(
        self,
        opponents: str = "chaser",
        players: int = 1,
        config: GameConfig | None = None,
        seed: int = 0,
        max_cycles: int | None = 300,
        render_mode: str | None = None,
        reward: str = "goal",
        start: str = "kickoff",
        recordings: str | None = None,
        mates: str = "fnb",
        teammates: int = 0,
    ) -> None:
        from .tools.match import make_policy  # the policies live with the match tools

        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(f"render_mode must be None, 'rgb_array' or 'rerun', got {render_mode!r}")
        if recordings is not None and render_mode != "rerun":
            raise ValueError("recordings (a folder for the episodes' .rrd files) go with render_mode 'rerun' only")
        if render_mode == "rerun" and recordings is None:  # a fresh folder of its own; `recordings` names it
            import tempfile

            recordings = tempfile.mkdtemp(prefix="soccer3d-episodes-")
        self.render_mode, self.recordings = render_mode, recordings
        self._recording, self._recorded = None, 0
        self.reward = rewards.check_reward(reward, REWARDS)
        if start not in STARTS:
            raise ValueError(f"start must be one of {', '.join(STARTS)}, got {start!r}")
        self.start = start
        if start == "pass" and teammates < 1:
            raise ValueError(f"the pass start needs a team-mate to pass to, got teammates={teammates}")
        self.game = Game(config or GameConfig.draw(seed), Roster.full(1 + teammates, players))
        self.episode = Episode(self.game, max_cycles)
        self._view = None
        self._make_policy, self._specs = make_policy, {"mates": mates, "opponents": opponents}
        for spec in self._specs.values():  # a bad name fails here, not at the first reset
            make_policy(spec, np.random.default_rng(0))
        side = self.game.world.side
        self._groups = {"mates": np.flatnonzero(side == 0)[1:], "opponents": np.flatnonzero(side == 1)}
        f = self.game.config.field
        self._lo, self._hi = numeric.action_bounds(f.half_length, f.half_width, f.wall_height)
        self.action_space = spaces.Box(-1.0, 1.0, (len(self._lo),), np.float32)
        size = len(numeric.observation_names(self.game.objects))
        self.observation_space = spaces.Box(-np.inf, np.inf, (size,), np.float32)
        self._policies = {}
        self._percepts = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        if seed is None:  # every episode other noise, from the generator Gymnasium seeded
            seed = int(self.np_random.integers(2**62))
        self._percepts = self.game.reset(seed=seed)
        self._policies = {
            group: self._make_policy(self._specs[group], stream(seed, "team", k))
            for k, group in enumerate(("mates", "opponents"))
            if len(self._groups[group])
        }
        if self.start != "kickoff":
            self._place(self.start, stream(seed, "start"))
        self.episode.start()
        self._passed = False  # the learner has touched the ball
        if self.render_mode == "rerun":
            self._record_episode()
        return self._observation(), {}

    def step(self, action):
        if self._percepts is None:
            raise RuntimeError("call reset before step")
        a = np.asarray(action, float).reshape(1, -1)
        vectors = self._lo + (np.clip(a, -1.0, 1.0) + 1.0) / 2.0 * (self._hi - self._lo)
        cycle, all_rewards, limit = self.episode.step(self._actions(vectors))
        self._percepts = cycle.percepts
        every = {name: float(r[0]) for name, r in all_rewards.items()}  # the learner's
        every["pass"] = self._pass_outcome(cycle, self.episode.began_in_play)
        terminated = cycle.playmode == "GameOver" or (self.start == "pass" and every["pass"] != 0.0)
        truncated = not terminated and limit
        if self._recording is not None:
            self._frame()
            if terminated or truncated:
                self._recording.close()
                self._recording = None
        return self._observation(), every[self.reward], terminated, truncated, {"rewards": every}

    def _pass_outcome(self, cycle, in_play: bool) -> float:
        """The "pass" reward of a cycle (see the module's docstring)."""
        for _, player in cycle.touches:
            if player == 0:
                self._passed = True
            elif self.game.world.side[player] == 0 and self._passed:
                return 1.0
            elif self.game.world.side[player] == 1:
                return -1.0
        left_play = in_play and cycle.playmode != "PlayOn"
        return -1.0 if left_play and cycle.scored[0] == 0 else 0.0

    def _place(self, start: str, rng: np.random.Generator) -> None:
        """A drawn start: one cycle of BeforeKickOff (the policies take their first percept, which carries
        GameInfo), then the trainer's placement in PlayOn, then one cycle for the percepts to show it."""
        self._idle_cycle()
        w = self.game.world
        others = np.concatenate([self._groups["mates"], self._groups["opponents"]])
        if start == "at_ball":
            ball = np.array([rng.uniform(-20.0, 20.0), rng.uniform(-15.0, 15.0)])
            angle = rng.uniform(-np.pi, np.pi, len(others))
            spots = ball + rng.uniform(3.0, 8.0, len(others))[:, None] * np.column_stack([np.cos(angle), np.sin(angle)])
            learner = ball - (1.0, 0.0)
        else:  # E3's test placement
            from .tools.passing_experiment import TEST_BALL, draw_test_placement

            ball = TEST_BALL
            learner, spots = draw_test_placement(rng, w.config.bodies.kick_reach, len(others))
        w.set_ball((*ball, w.config.bodies.ball_radius))
        players = np.concatenate([[0], others])
        w.teleport(players, np.vstack([learner, spots]), "start")
        if start == "pass":  # everybody looks at the ball (pan in the team frame)
            to_ball = (ball - np.vstack([learner, spots])) * w.team_sign[players, None]
            w.pan_tilt[players] = np.column_stack([np.arctan2(to_ball[:, 1], to_ball[:, 0]), np.zeros(len(players))])
        self.game.referee.set_mode("PlayOn")
        self._idle_cycle()

    def _actions(self, vectors: np.ndarray) -> Actions:
        """Everybody's commands: the learner's action vectors (1, len(ACTION_NAMES)), the others' policies'."""
        parts = [(np.array([0]), numeric.actions_from_vectors(vectors))]
        for group, policy in self._policies.items():
            idx = self._groups[group]
            parts.append((idx, policy.act(self._percepts.take(idx))))
        return Actions.combine(self.game.n_agents, parts)

    def _idle_cycle(self) -> None:
        """A cycle of a start (not of the episode): the learner idle, the others playing."""
        self._percepts = self.game.step(self._actions(np.zeros((1, len(numeric.ACTION_NAMES))))).percepts

    def render(self) -> np.ndarray | None:
        """With render_mode "rgb_array": the field from above (`soccer.sim.render.TopView`, 480 x 320); with
        "rerun" every step is recorded as it is played, and this returns None."""
        if self.render_mode != "rgb_array":
            return None
        if self._view is None:
            from .sim.render import TopView

            self._view = TopView(self.game.world)
        return self._view.render()

    def close(self) -> None:
        if self._view is not None:
            self._view.close()
            self._view = None
        if self._recording is not None:
            self._recording.close()
            self._recording = None

    def _record_episode(self) -> None:
        """With render_mode "rerun": a recording of the episode now starting, RECORDINGS/episode_<k>.rrd (the
        last one closed first; each file is whole once closed, as `soccer match --rrd` writes)."""
        from .tools.files import output_dir
        from .tools.recording import Recording

        if self._recording is not None:
            self._recording.close()
        folder = output_dir(self.recordings, "recordings")
        f = self.game.config.field
        self._recording = Recording(folder / f"episode_{self._recorded}.rrd", f, *f.landmarks())
        self._recorded += 1
        self._recording.name_players(self.game.names, self.game.sides)
        self._frame()

    def _frame(self) -> None:
        w, g = self.game.world, self.game
        self._recording.game(w.time, w.player_pos, g.sides, w.ball_pos, g.playmode, g.score, game_time=g.game_time)

    def _observation(self) -> np.ndarray:
        return numeric.observation_vectors(self._percepts.observation())[0]


gymnasium.register("soccer3d/OneVsOne-v0", entry_point=SoloEnv, kwargs={"opponents": "chaser"})
gymnasium.register("soccer3d/Striker-v0", entry_point=SoloEnv, kwargs={"opponents": "fnb"})
gymnasium.register(
    "soccer3d/OneVsOneAtBall-v0", entry_point=SoloEnv, kwargs={"opponents": "chaser", "start": "at_ball"}
)
gymnasium.register(
    "soccer3d/Pass-v0",
    entry_point=SoloEnv,
    kwargs={
        "opponents": "fnb",
        "players": 4,
        "mates": "fnb",
        "teammates": 3,
        "start": "pass",
        "reward": "pass",
        "max_cycles": 100,
    },
)
