"""Team policies. A policy turns the percepts of its team's agents into their commands, all at once:

    class MyTeam:
        def act(self, percepts: Percepts) -> Actions: ...

`act` first receives the percepts that carry GameInfo (who each agent is, the field, the bodies).
A policy that localizes exposes its `localizer` (soccer.agent.localizer.Localizer), so that matches can
record and score it; one that names its kicks, its `intents` (agent -> "pass", "shot", ...). `TwoTeams`
plays two such policies against each other in one game. A policy may offer `join(right)`: one policy
for the agents of both teams that plays each side as the two would (the paper's agents use it to
step all 22 agents together), or None.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from ..protocol.actions import FIELDS, Actions
from ..protocol.percepts import Percepts

INTENTS = ("pass", "shot", "dribble", "clear")


class Policy(Protocol):
    def act(self, percepts: Percepts) -> Actions: ...


class PolicyError(Exception):
    """A team policy failed: it raised (anything but Ctrl-C, SystemExit included), or returned or
    exposed what its contract does not allow. The message names the policy and the cycle; the
    original exception, if any, is the cause."""


def _guard(name: str, cycle: int | None, what: str, call, *args):
    """`call(*args)`, with any failure but Ctrl-C turned into a PolicyError naming the policy."""
    try:
        return call(*args)
    except KeyboardInterrupt:
        raise
    except PolicyError:
        raise
    except BaseException as e:  # SystemExit too: a policy cannot end the match for the engine
        when = f" in cycle {cycle}" if cycle is not None else ""
        raise PolicyError(f"policy {name} failed{when}: {what} raised {type(e).__name__}: {e}") from e


class TwoTeams:
    """The left policy acts for the left agents on their percepts, the right one for the right's, or
    the policy `left.join(right)` gives for all of them at once. `names` name them in errors
    (`PolicyError`): whatever a policy raises, returns or exposes is checked here."""

    def __init__(self, left: Policy, right: Policy, names: tuple[str, str] = ("left", "right")) -> None:
        self.policies = (left, right)
        self.names = tuple(names)
        join = getattr(left, "join", None)
        self.joint = _guard(f"{self.names[0]}", None, "join", join, right) if callable(join) else None
        if self.joint is not None and not callable(getattr(self.joint, "act", None)):
            raise PolicyError(
                f"policy {self.names[0]}: join returned {type(self.joint).__name__}, not a policy with "
                "an act(percepts) method (or None)"
            )
        self.members: tuple[np.ndarray, np.ndarray] | None = None
        self.cycle = 0

    def act(self, percepts: Percepts) -> Actions:
        if percepts.info is not None:
            side = np.array([int(g.side) for g in percepts.info])
            self.members = (np.flatnonzero(side == 0), np.flatnonzero(side == 1))
        if self.members is None:
            raise ValueError("the first percepts must carry GameInfo (the percept right after init)")
        self.cycle += 1
        if self.joint is not None:
            return self._checked(self._joint_name, self.joint, percepts, len(percepts))
        for idx, policy, name in zip(self.members, self.policies, self.names):
            if len(idx) == len(percepts):  # one team is every agent (a team alone: an agent process's)
                return self._checked(name, policy, percepts, len(idx))
        parts = [
            (idx, self._checked(name, policy, percepts.take(idx), len(idx)))
            for idx, policy, name in zip(self.members, self.policies, self.names)
            if len(idx)
        ]
        return Actions.combine(len(percepts), parts)

    @property
    def _joint_name(self) -> str:
        return f"{self.names[0]} (joined with {self.names[1]})"

    def _checked(self, name: str, policy, percepts: Percepts, n: int) -> Actions:
        out = _guard(name, self.cycle, "act", policy.act, percepts)
        if not isinstance(out, Actions):
            raise PolicyError(
                f"policy {name} failed in cycle {self.cycle}: act returned {type(out).__name__}, not Actions"
            )
        if len(out) != n:
            raise PolicyError(
                f"policy {name} failed in cycle {self.cycle}: act returned the actions of {len(out)} agents for its {n}"
            )
        # arrays a policy changed after building its Actions are checked again, as any Actions are
        return _guard(name, self.cycle, "its actions", lambda: Actions(**{f: getattr(out, f) for f in FIELDS}))

    def _acting(self):
        """(agent indices, policy, name) of whoever acts."""
        if self.joint is not None:
            return [(np.arange(sum(map(len, self.members or ()))), self.joint, self._joint_name)]
        return list(zip(self.members or (), self.policies, self.names))

    def localizers(self) -> list:
        """(agent indices, localizer) of the policies that localize, once they have started; a localizer
        must give `position` (A, 2) and `estimate()` for its A agents."""
        out = []
        for idx, policy, name in self._acting():
            loc = getattr(policy, "localizer", None)
            if not len(idx) or loc is None:
                continue
            position = _guard(name, self.cycle, "localizer.position", lambda: np.asarray(loc.position, float))
            if position.shape != (len(idx), 2) or not callable(getattr(loc, "estimate", None)):
                raise PolicyError(
                    f"policy {name} failed in cycle {self.cycle}: its localizer must have position "
                    f"({len(idx)}, 2) and estimate(), got position of shape {position.shape}"
                )
            out.append((idx, loc))
        return out

    def ball_beliefs(self) -> list:
        """(agent indices, where each believes the ball is (A, 2), team frame, NaN if unknown) of the
        policies that say so (`ball_belief`)."""
        out = []
        for idx, policy, name in self._acting():
            if not len(idx) or getattr(policy, "ball_belief", None) is None:
                continue
            ball = _guard(name, self.cycle, "ball_belief", lambda: np.asarray(policy.ball_belief, float))
            if ball.shape != (len(idx), 2):
                raise PolicyError(
                    f"policy {name} failed in cycle {self.cycle}: its ball_belief must have shape ({len(idx)}, 2), "
                    f"got {ball.shape}"
                )
            out.append((idx, ball))
        return out

    @property
    def intents(self) -> dict[int, str]:
        """The kicks commanded in the last cycle, as their policies named them: agent index -> intent
        (one of INTENTS, for an agent of the policy's own)."""
        return self._declared("intents", lambda v: v in INTENTS, f"one of {', '.join(INTENTS)}")

    @property
    def passes(self) -> dict[int, object]:
        """What the passes commanded in the last cycle were decided on, by the policies that say so
        (`PaperTeam.passes`): agent index -> its record."""
        return self._declared("passes", lambda v: v is not None, "its record of the pass")

    def _declared(self, attr: str, valid, what: str) -> dict:
        """A per-agent dict the policies declare (`attr`), by agent index of the game."""
        out = {}
        for idx, policy, name in self._acting():
            declared = getattr(policy, attr, {})
            if not isinstance(declared, dict):
                raise PolicyError(
                    f"policy {name} failed in cycle {self.cycle}: {attr} must be a dict, got {type(declared).__name__}"
                )
            for i, v in declared.items():
                if not (isinstance(i, (int, np.integer)) and 0 <= i < len(idx)) or not valid(v):
                    raise PolicyError(
                        f"policy {name} failed in cycle {self.cycle}: {attr} maps its agent index "
                        f"(0-{len(idx) - 1}) to {what}, got {i!r}: {v!r}"
                    )
                out[int(idx[i])] = v
        return out
