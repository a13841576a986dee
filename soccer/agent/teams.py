"""Team policies. A policy turns the percepts of its team's agents into their commands, all at once:

    class MyTeam:
        def act(self, percepts: Percepts) -> Actions: ...

`act` first receives the percepts that carry GameInfo (who each agent is, the field, the bodies).
A policy that localizes exposes its `localizer` (soccer.agent.localizer.Localizer), so that matches can
record and score it. `TwoTeams` plays two such policies against each other in one game.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from ..protocol.actions import Actions
from ..protocol.percepts import Percepts


class Policy(Protocol):
    def act(self, percepts: Percepts) -> Actions: ...


class TwoTeams:
    """The left policy acts for the left agents on their percepts, the right one for the right's."""

    def __init__(self, left: Policy, right: Policy) -> None:
        self.policies = (left, right)
        self.members: tuple[np.ndarray, np.ndarray] | None = None

    def act(self, percepts: Percepts) -> Actions:
        if percepts.info is not None:
            side = np.array([int(g.side) for g in percepts.info])
            self.members = (np.flatnonzero(side == 0), np.flatnonzero(side == 1))
        if self.members is None:
            raise ValueError("the first percepts must carry GameInfo (the percept right after init)")
        parts = [(idx, policy.act(percepts.take(idx))) for idx, policy in zip(self.members, self.policies) if len(idx)]
        return Actions.combine(len(percepts), parts)
