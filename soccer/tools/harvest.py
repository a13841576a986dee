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
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..agent.passing import FEATURES, LANE_FEATURES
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
    *LANE_FEATURES,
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
        lanes = np.asarray(c.lanes, float)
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
                    **{name: float(v) for name, v in zip(LANE_FEATURES, lanes[t])},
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
    kinds.update({f: pa.float64() for f in (*FEATURES, *LANE_FEATURES)})
    return pa.schema([(c, kinds.get(c, pa.string())) for c in COLUMNS])


# ---------------------------------------------------------------------- classifiers trained on matches
MATCH_MODELS = ("fnb_match", "gnb_match", "fnb_match_learned")
LANES = "_lanes"  # the suffix of the models that weigh the lane attributes beside the paper's five


def attributes(lanes: bool = False) -> tuple[str, ...]:
    """The attributes a match classifier learns from: the paper's five, and with `lanes` the lane's two."""
    return (*FEATURES, *LANE_FEATURES) if lanes else FEATURES


def training_examples(table, lanes: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """The examples a classifier of eq. (56) learns from harvested rows (a table with COLUMNS): one per
    pass, chosen team-mate and opponent its passer saw, the five attributes (X (n, 5)) and the pass's
    outcome (y (n,)). Passes whose passer saw no opponent are left out: eq. (56) weighs opponents.
    Labelling every opponent's pair with the pass's outcome is E3's labelling (one opponent per
    episode) carried over to several. With `lanes`, the lane attributes follow the five (X (n, 7))."""
    keep, X = _examples(table, lanes)
    return X[keep], np.asarray(table.column("label").to_pylist(), dtype=object)[keep].astype(str)


def _examples(table, lanes: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """Which rows are training examples (the chosen team-mate, an opponent seen), and every row's attributes."""
    chosen = np.asarray(table.column("chosen").to_numpy(zero_copy_only=False), bool)
    names = attributes(lanes)
    X = np.column_stack([table.column(f).to_numpy(zero_copy_only=False) for f in names]).astype(float)
    return chosen & np.isfinite(X).all(axis=1), X


def train_match_models(X: np.ndarray, y: np.ndarray, seed: int = 0) -> dict:
    """FNB (the hand-set fuzzy sets), GNB and FNB with fuzzy sets learnt from these examples (as E3's
    `fnb_learned`, folds from the seed's stream), trained on match episodes: on the paper's five
    attributes (X (n, 5)), or on those and the lane's two (X (n, 7); the models' names end in LANES)."""
    from decision.learning import learn_partitions
    from decision.naive_bayes import FuzzyNaiveBayes, GaussianNaiveBayes

    from ..agent.passing import HAND_PARTITIONS, LANE_PARTITIONS
    from ..seeding import stream

    lanes = X.ndim == 2 and X.shape[1] == len(FEATURES) + len(LANE_FEATURES)
    partitions = (*HAND_PARTITIONS, *LANE_PARTITIONS) if lanes else HAND_PARTITIONS
    if X.ndim != 2 or X.shape[1] != len(partitions):
        raise ValueError(f"X must have the 5 or 7 attributes of attributes(), got shape {X.shape}")
    if len(X) < 10 or len(set(y)) < 2:
        raise ValueError(f"training needs at least 10 examples of both outcomes, got {len(X)} of {sorted(set(y))}")
    learned, _, _ = learn_partitions(X, y, partitions, stream(seed, "match-folds"))
    models = (
        FuzzyNaiveBayes(partitions).fit(X, y),
        GaussianNaiveBayes(len(partitions)).fit(X, y),
        FuzzyNaiveBayes(learned).fit(X, y),
    )
    return {name + (LANES if lanes else ""): model for name, model in zip(MATCH_MODELS, models)}


def train(episodes, models_dir, seed: int = 0, lanes: bool = False) -> dict:
    """`soccer train`: the match classifiers from a harvest's Parquet file, written to models_dir as
    NAME.json (each all or nothing); with `lanes`, those that weigh the lane attributes too. A summary:
    the examples, their outcomes and the files."""
    import pyarrow.parquet as pq

    from .files import output_dir, write_text

    try:
        table = pq.read_table(episodes)
    except (OSError, ValueError) as e:  # pyarrow: ArrowInvalid is a ValueError
        raise ValueError(f"cannot read the episodes {episodes}: {e}") from None
    missing = [c for c in ("chosen", "label", *attributes(lanes)) if c not in table.column_names]
    if missing:
        raise ValueError(f"{episodes} is not a harvest of pass episodes: it has no column {', '.join(missing)}")
    X, y = training_examples(table, lanes)
    models = train_match_models(X, y, seed)
    folder = output_dir(models_dir, "--models")
    files = [str(write_text(folder / f"{name}.json", m.to_json(), "model")) for name, m in models.items()]
    labels, counts = np.unique(y, return_counts=True)
    return {"examples": len(X), "outcomes": dict(zip(labels.tolist(), counts.tolist())), "models": files}


def pass_scores(model, table) -> tuple[np.ndarray, np.ndarray]:
    """How well `model` foresees the harvested passes: per pass whose passer saw an opponent, eq. (56)'s
    score of the chosen team-mate (the least P(SUCCESS) over the opponents) and whether it succeeded."""
    keep, X = _examples(table, model.n_features > len(FEATURES))
    y = np.asarray(table.column("label").to_pylist(), dtype=object)[keep]
    policy = np.unique(np.asarray(table.column("policy").to_pylist(), dtype=object), return_inverse=True)[1]
    passes = np.column_stack([policy, table.column("seed").to_numpy(), table.column("pass").to_numpy()])[keep]
    p = model.predict_proba(X[keep])[:, list(model.classes_).index(SUCCESS)]
    _, inverse = np.unique(passes, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    score = np.full(inverse.max() + 1 if len(inverse) else 0, np.inf)
    np.minimum.at(score, inverse, p)
    success = np.zeros(len(score), bool)
    success[inverse] = y == SUCCESS
    return score, success


def auc(score: np.ndarray, positive: np.ndarray) -> tuple[float, float]:
    """The area under the ROC curve of `score` for the `positive` cases (the Mann-Whitney statistic, ties
    counted half) and its standard error (Hanley and McNeil, 1982)."""
    from scipy.stats import rankdata

    positive = np.asarray(positive, bool)
    n1, n2 = int(positive.sum()), int((~positive).sum())
    if n1 == 0 or n2 == 0:
        raise ValueError(f"an AUC needs both outcomes, got {n1} positive and {n2} negative")
    ranks = rankdata(score)
    a = (ranks[positive].sum() - n1 * (n1 + 1) / 2) / (n1 * n2)
    q1, q2 = a / (2 - a), 2 * a * a / (1 + a)
    se = math.sqrt((a * (1 - a) + (n1 - 1) * (q1 - a * a) + (n2 - 1) * (q2 - a * a)) / (n1 * n2))
    return float(a), se
