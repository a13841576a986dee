"""The create/init handshake: which agents play, for which team, with which uniform number.

The first team name to arrive plays left, the second right, a third is refused; unum 0 means the
next free number; at most 11 per team; a duplicate unum is refused (docs/protocol.md section 2).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..protocol.constants import MAX_TEAM_SIZE
from ..protocol.side import Side


@dataclass(frozen=True)
class Slot:
    """One agent: its side, its team's name and its unum."""

    side: Side
    team: str
    unum: int

    @property
    def name(self) -> str:
        return f"{self.side.lower}_{self.unum}"


class Roster:
    """Collects `init` calls; `slots()` gives the agents in play order (left by unum, then right)."""

    def __init__(self) -> None:
        self._teams: list[str] = []
        self._unums: tuple[set[int], set[int]] = (set(), set())

    def init(self, teamname: str, unum: int = 0) -> Slot:
        """Join `teamname` with `unum` (0: the next free number). Raises ValueError on a third team,
        a duplicate or out-of-range unum, a full team or an illegal team name."""
        if (
            not isinstance(teamname, str)
            or not teamname
            or not teamname.isprintable()
            or any(c in teamname for c in " ()")
        ):
            raise ValueError(f"team name must be printable ASCII without spaces or parentheses, got {teamname!r}")
        if isinstance(unum, bool) or int(unum) != unum:
            raise ValueError(f"unum must be an integer, got {unum!r}")
        unum = int(unum)
        if teamname not in self._teams:
            if len(self._teams) == 2:
                raise ValueError(
                    f"a third team cannot join: {teamname!r} (playing: {self._teams[0]!r}, {self._teams[1]!r})"
                )
            self._teams.append(teamname)
        side = self._teams.index(teamname)
        taken = self._unums[side]
        if unum == 0:
            free = [u for u in range(1, MAX_TEAM_SIZE + 1) if u not in taken]
            if not free:
                raise ValueError(f"team {teamname!r} is full ({MAX_TEAM_SIZE} players)")
            unum = free[0]
        if not 1 <= unum <= MAX_TEAM_SIZE:
            raise ValueError(f"unum must be in 1..{MAX_TEAM_SIZE} (or 0 for the next free), got {unum}")
        if unum in taken:
            raise ValueError(f"unum {unum} is already taken in team {teamname!r}")
        taken.add(unum)
        return Slot(Side(side), teamname, unum)

    @property
    def teams(self) -> tuple[str, ...]:
        return tuple(self._teams)

    def slots(self) -> tuple[Slot, ...]:
        return tuple(
            Slot(Side(side), self._teams[side], u)
            for side in (0, 1)
            if side < len(self._teams)
            for u in sorted(self._unums[side])
        )

    @classmethod
    def full(cls, left: int = 11, right: int = 11, names: tuple[str, str] = ("Left", "Right")) -> Roster:
        """A roster of `left` and `right` players numbered 1..n."""
        roster = cls()
        for name, n in zip(names, (left, right)):
            if not 0 <= n <= MAX_TEAM_SIZE:
                raise ValueError(f"team size must be in 0..{MAX_TEAM_SIZE}, got {n}")
            for u in range(1, n + 1):
                roster.init(name, u)
        return roster
