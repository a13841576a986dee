"""Pass episodes from matches: every pass a policy declares in a match (a kick it names "pass" in its
`intents`, carried out by the world), with what its passer weighed and how it ended.

What the passer weighed comes from the policy (`PaperTeam.passes`, a `PassChoice`): the five attributes
of eq. (56) for every usable team-mate x opponent pair it saw, from its own percept at the kick, and the
team-mate it chose. How it ended comes from the match's `Cycle` stream: the first touch of the ball by
another player ends it, SUCCESS if a team-mate (the chosen one or not: `first_touch` says who), MISS if an
opponent; it is a MISS too if play stops before anyone touches it (out of the field, a goal) or nobody
does within `PASS_TIMEOUT` s of game time. A pass still open when the match ends is left out.

The rows are long: one per (pass, usable team-mate, opponent seen), the chosen team-mate's flagged, so
that a classifier can be trained on the chosen pair with each opponent, as E3 trains on one, or on
anything else. A pass whose passer saw no opponent has one row per team-mate with NaN opponent
attributes. `harvest` plays self-play matches on a backend (`soccer.tools.parallel`) and writes the rows
as Parquet, with the game's seed and time of every pass so that it can be replayed.
"""

from __future__ import annotations

import json
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..agent.passing import FEATURES
from ..sim.game import Cycle
from ..sim.roster import Roster
from .passing_experiment import MISS, PASS_TIMEOUT, SUCCESS

COLUMNS = (
    "seed",
    "policy",
    "pass",
    "time",
    "passer",
    "mate",
    "opponent",
    "chosen",
    *FEATURES,
    "label",
    "ended",
    "first_touch",
)


@dataclass
class _Open:
    """A pass in flight."""

    passer: int
    time: float
    playmode: str
    choice: object  # the policy's PassChoice


@dataclass
class PassLog:
    """The pass episodes of one match, from its `Cycle` stream: call it with every cycle (the `on_cycle`
    of `soccer.tools.match.play`) while `teams` (`TwoTeams`) still holds that cycle's intents. `names`
    and `sides`: the game's agents (`Game.names`, `Game.sides`)."""

    names: tuple[str, ...]
    sides: np.ndarray
    teams: object
    episodes: list[dict] = field(default_factory=list)
    open: _Open | None = None

    def __call__(self, cycle: Cycle) -> None:
        names, sides = self.names, self.sides
        if self.open is not None:
            p = self.open
            for _, player in cycle.touches:
                if player != p.passer:
                    label = SUCCESS if sides[player] == sides[p.passer] else MISS
                    self._end(label, ("mate" if label == SUCCESS else "opponent"), names[player])
                    break
            else:
                if cycle.playmode != "PlayOn" and cycle.playmode != p.playmode:
                    self._end(MISS, "out of play", "")
                elif cycle.game_time - p.time > PASS_TIMEOUT:
                    self._end(MISS, "timeout", "")
        passes = self.teams.passes
        for agent, intent in self.teams.intents.items():
            if intent == "pass" and cycle.kicked[agent] and agent in passes:
                self.open = _Open(agent, cycle.game_time, cycle.playmode, passes[agent])

    def _end(self, label: str, ended: str, first_touch: str) -> None:
        p, self.open = self.open, None
        self.episodes.append(
            {
                "time": p.time,
                "passer": self.names[p.passer],
                "choice": p.choice,
                "label": label,
                "ended": ended,
                "first_touch": first_touch,
            }
        )


def rows(episodes: Sequence[dict], seed: int, policy: str, first: int = 0) -> list[dict]:
    """The long rows of a match's pass episodes (numbered from `first`)."""
    out = []
    for k, e in enumerate(episodes):
        c = e["choice"]
        f = np.asarray(c.features, float)
        opponents = list(c.opponents) or [""]
        for t, mate in enumerate(c.mates):
            for o, opponent in enumerate(opponents):
                values = f[t, o]
                row = {
                    "seed": seed,
                    "policy": policy,
                    "pass": first + k,
                    "time": e["time"],
                    "passer": e["passer"],
                    "mate": str(mate),
                    "opponent": str(opponent),
                    "chosen": t == c.chosen,
                    **{name: float(v) for name, v in zip(FEATURES, values)},
                    "label": e["label"],
                    "ended": e["ended"],
                    "first_touch": e["first_touch"],
                }
                out.append(row)
    return out


def harvest_match(job: tuple) -> dict:
    """One self-play match (what a backend maps): (policy, seed, settings) -> its pass rows, or
    {"failed": why}."""
    from .match import build_teams, run_match
    from .tournament import Settings

    policy, seed, raw = job
    settings = Settings(**raw)  # it makes a field size given as a list a tuple
    cfg = settings.config(seed)
    teams = build_teams(cfg, policy, policy)
    slots = Roster.full(settings.players, settings.players).slots()
    log = PassLog(tuple(s.name for s in slots), np.array([int(s.side) for s in slots]), teams)
    result = run_match(cfg, policy, policy, settings.players, progress=False, on_cycle=log, teams=teams)
    if not result["complete"] and result["failed"] is None:  # Ctrl-C or SIGTERM: they stop the harvest
        raise KeyboardInterrupt(result["stopped"])
    if not result["complete"]:
        return {"policy": policy, "seed": seed, "failed": result["stopped"]}
    return {"policy": policy, "seed": seed, "rows": rows(log.episodes, seed, policy), "passes": len(log.episodes)}


def harvest(policies: Sequence[str], seeds: Sequence[int], settings, out, on=None) -> dict:
    """Self-play matches of every policy on every seed, on the backend `on` (default: local, one worker
    per core); their pass rows written to `out` (Parquet, all or nothing, with the settings and the
    versions in its metadata). A summary per policy: matches, passes, the share that succeeded, how
    they ended."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    from ..provenance import provenance
    from .files import write_file
    from .parallel import Local

    on = on or Local()
    jobs = [(p, s, settings.as_dict()) for s in seeds for p in policies]
    start = time.perf_counter()
    results = [None] * len(jobs)
    for i, r in on.imap(harvest_match, jobs):
        results[i] = r  # in the order of the jobs: the file is the same whatever finished first
    failures = [r for r in results if "failed" in r]
    table = [row for r in results if "rows" in r for row in r["rows"]]
    meta = {"settings": settings.as_dict(), "seeds": list(seeds), "policies": list(policies), "versions": provenance()}
    data = pa.Table.from_pylist(table, schema=_schema()).replace_schema_metadata({"soccer3d_harvest": json.dumps(meta)})
    path = write_file(out, lambda tmp: pq.write_table(data, tmp), "episodes")
    summary = {}
    for policy in policies:
        mine = [r for r in results if r["policy"] == policy and "rows" in r]
        chosen = [row for r in mine for row in r["rows"] if row["chosen"]]
        passes = {(row["seed"], row["pass"]): row for row in chosen}
        ended: dict[str, int] = {}
        for row in passes.values():
            ended[row["ended"]] = ended.get(row["ended"], 0) + 1
        n = len(passes)
        summary[policy] = {
            "matches": len(mine),
            "passes": n,
            "success": sum(row["label"] == SUCCESS for row in passes.values()) / n if n else None,
            "ended": ended,
        }
    return {
        "out": str(path),
        "rows": len(table),
        "policies": summary,
        "failures": [{k: f[k] for k in ("policy", "seed", "failed")} for f in failures],
        "wall_seconds": time.perf_counter() - start,
        "backend": on.name,
        "workers": on.workers,
    }


def _schema():
    import pyarrow as pa

    kinds = {"seed": pa.int64(), "pass": pa.int64(), "time": pa.float64(), "chosen": pa.bool_()}
    kinds.update({f: pa.float64() for f in FEATURES})
    return pa.schema([(c, kinds.get(c, pa.string())) for c in COLUMNS])
