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

from ..protocol.actions import Actions
from ..protocol.percepts import Percepts


class Policy(Protocol):
    def act(self, percepts: Percepts) -> Actions: ...


class TwoTeams:
    """The left policy acts for the left agents on their percepts, the right one for the right's, or
    the policy `left.join(right)` gives for all of them at once."""

    def __init__(self, left: Policy, right: Policy) -> None:
        self.policies = (left, right)
        join = getattr(left, "join", None)
        self.joint = join(right) if join is not None else None
        self.members: tuple[np.ndarray, np.ndarray] | None = None

    def act(self, percepts: Percepts) -> Actions:
        if percepts.info is not None:
            side = np.array([int(g.side) for g in percepts.info])
            self.members = (np.flatnonzero(side == 0), np.flatnonzero(side == 1))
        if self.members is None:
            raise ValueError("the first percepts must carry GameInfo (the percept right after init)")
        if self.joint is not None:
            return self.joint.act(percepts)
        parts = [(idx, policy.act(percepts.take(idx))) for idx, policy in zip(self.members, self.policies) if len(idx)]
        return Actions.combine(len(percepts), parts)

    def _acting(self):
        """(agent indices, policy) of whoever acts."""
        if self.joint is not None:
            return [(np.arange(sum(map(len, self.members or ()))), self.joint)]
        return list(zip(self.members or (), self.policies))

    def localizers(self) -> list:
        """(agent indices, localizer) of the policies that localize, once they have started."""
        return [(idx, loc) for idx, policy in self._acting()
                if len(idx) and (loc := getattr(policy, "localizer", None)) is not None]

    @property
    def intents(self) -> dict[int, str]:
        """The kicks commanded in the last cycle, as their policies named them: agent index -> intent."""
        return {int(idx[i]): what for idx, policy in self._acting() for i, what in getattr(policy, "intents", {}).items()}
