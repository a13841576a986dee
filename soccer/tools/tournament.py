"""Tournaments: every policy against every other over the same seeds, on both sides, and who is better
than whom with what confidence.

The schedule is every ordered pair of distinct policies on every seed (each policy plays both sides of
every pairing on the same seeds: common random numbers between pairings), seed by seed, so that a
stopped tournament covers the pairings evenly. A backend (`soccer.tools.parallel`) plays the matches;
this process alone writes their rows, one per finished match, to `DIR/results.parquet` (replaced whole
and atomically at most once a second while matches finish, and when the run ends however it ends, so
that Ctrl-C, SIGTERM or a lost worker keeps every finished row; a killed driver loses at most the last
second's, which a run again plays again). A run on the same `DIR` plays only the matches it lacks; a
match whose worker died is played again; a match that failed (its policy raised, the physics failed) is
reported and not written, so a later run tries it again. `DIR/tournament.json` holds the settings
that every row was played with: another run on the same `DIR` must give the same ones.

The report (`report`, `report_html`): Bradley-Terry ratings fitted by maximum a posteriori on
win/draw/loss with a draw as half a win, in Elo points about the mean policy, with 95 % intervals by a
bootstrap over seeds (every match of a drawn seed goes in together, which keeps the common random
numbers); the goal difference and the goals a match of every pairing with t intervals over seeds, and
its goals, shots and the matches each side shot in; pass completion per policy with a bootstrap interval
(passes of one match are not independent, seeds are).
"""

from __future__ import annotations

import dataclasses
import html
import json
import math
import shlex
import sys
import time
from collections.abc import Sequence
from contextlib import closing
from pathlib import Path

import numpy as np

from ..protocol.field import Field
from ..provenance import provenance
from ..seeding import check_seed, stream
from ..sim.config import PHYSICS, GameConfig
from .files import Terminated, output_dir, write_file, write_text

RESULTS = "results.parquet"
SETTINGS = "tournament.json"
REPORT = "report.html"
PRIOR_SD = 3.0  # of a strength, in logits (521 Elo points): keeps a policy that wins every match finite
BOOTSTRAP = 2000
# the results file is written again at most this often (s) while matches finish, and at the end: at 10,000 rows
# a write takes 0.2 s, so that a driver of a hundred workers would otherwise spend its time writing
WRITE_EVERY = 1.0
ELO = 400 / math.log(10)  # Elo points per logit
Z95 = 1.959963984540054


@dataclasses.dataclass(frozen=True)
class Settings:
    """What every match of a tournament shares: the game of each seed is drawn from these."""

    half: float = 60.0
    players: int = 11
    physics: str = "event"
    field_size: tuple[float, float] | None = None
    ball_mass: float | None = None
    goal_height: float = 2.0

    def __post_init__(self) -> None:
        if not (isinstance(self.half, (int, float)) and math.isfinite(self.half) and 0 < self.half <= 3600):
            raise ValueError(f"half must last 0-3600 s, got {self.half!r}")
        if not (isinstance(self.players, (int, np.integer)) and 1 <= self.players <= 11):
            raise ValueError(f"players must be an integer 1-11, got {self.players!r}")
        if self.physics not in PHYSICS:
            raise ValueError(f"physics must be one of {', '.join(PHYSICS)}, got {self.physics!r}")
        if self.field_size is not None:
            object.__setattr__(self, "field_size", tuple(float(v) for v in self.field_size))
        self.config(0)  # a field, ball or goal the game refuses is refused here, before anything plays

    def config(self, seed: int) -> GameConfig:
        """The game of `seed`."""
        from .match import match_config

        base = GameConfig.draw(
            seed,
            field_size=self.field_size,
            ball_mass=self.ball_mass,
            field=Field(goal_height=self.goal_height),
            physics=self.physics,
        )
        return match_config(self.half, base)

    def as_dict(self) -> dict:
        return dataclasses.asdict(self) | {"field_size": None if self.field_size is None else list(self.field_size)}

    def replay(self, left: str, right: str, seed: int) -> str:
        """The `soccer match` command that plays this match alone."""
        words = ["soccer", "match", "--seed", str(seed), "--left", left, "--right", right]
        words += ["--half", f"{self.half:g}", "--players", str(self.players)]
        if self.physics != "event":
            words += ["--physics", self.physics]
        if self.field_size is not None:
            words += ["--field", f"{self.field_size[0]:g}x{self.field_size[1]:g}"]
        if self.ball_mass is not None:
            words += ["--ball-mass", f"{self.ball_mass:g}"]
        if self.goal_height != 2.0:
            words += ["--goal-height", f"{self.goal_height:g}"]
        return shlex.join(words)


def parse_seeds(text: str) -> list[int]:
    """`N` (seeds 0 .. N-1) or `A:B` (seeds A .. B-1)."""
    lo, sep, hi = text.partition(":")
    try:
        a, b = (int(lo), int(hi)) if sep else (0, int(lo))
    except ValueError:
        raise ValueError(f"--seeds is N (seeds 0 .. N-1) or A:B (seeds A .. B-1), got {text!r}") from None
    if b <= a:
        raise ValueError(f"--seeds {text!r} holds no seed: give N >= 1, or A:B with B > A")
    check_seed(a), check_seed(b - 1)
    return list(range(a, b))


def parse_policies(text: str, least: int = 2) -> list[str]:
    """Comma-separated POLICY names (see `soccer.tools.match`), at least `least` (a tournament's two), each
    once; each is built once here, so that one that cannot be loaded or built fails before any match."""
    from .match import make_policy

    names = [p.strip() for p in text.split(",") if p.strip()]
    if len(names) < least:
        raise ValueError(f"--policies needs at least {least} policies, got {text!r}")
    if len(set(names)) != len(names):
        raise ValueError(f"--policies names a policy twice: {text!r}")
    for name in names:
        make_policy(name, stream(0, "team", 0))
    return names


def schedule(policies: Sequence[str], seeds: Sequence[int]) -> list[tuple[str, str, int]]:
    """(left, right, seed) of every match: every ordered pair of distinct policies on every seed, seed by seed."""
    return [(a, b, s) for s in seeds for a in policies for b in policies if a != b]


def _side(result: dict, k: int, name: str) -> dict:
    side = ("left", "right")[k]
    err = result["localization_error_median"][k]
    return {
        f"{side}_policy": name,
        f"{side}_goals": result["score"][k],
        f"{side}_shots": result["shots"][k],
        f"{side}_passes_tried": result["passes_tried"][k],
        f"{side}_passes_completed": result["passes_completed"][k],
        f"{side}_possession": result["possession"][k],
        f"{side}_localization_error": err,
    }


def play_match(job: tuple) -> dict:
    """One tournament match, headless (what a backend maps): ((left name, spec), (right name, spec), seed,
    settings) -> its row, or {"failed": why} if its policy or the physics failed (or anything else went
    wrong). The versions are this worker's."""
    from .match import run_match

    (left, left_spec), (right, right_spec), seed, raw = job
    settings = Settings(**raw)  # it makes a field size given as a list a tuple
    start = time.perf_counter()
    try:
        cfg = settings.config(seed)
        result = run_match(cfg, left_spec, right_spec, settings.players, progress=False)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as e:  # noqa: BLE001 - one match's failure is reported, the tournament goes on
        return {"left_policy": left, "right_policy": right, "seed": seed, "failed": f"{type(e).__name__}: {e}"}
    if not result["complete"] and result["failed"] is None:  # Ctrl-C or SIGTERM stopped it: they stop the tournament
        raise (Terminated if result["stopped"] == "terminated" else KeyboardInterrupt)(result["stopped"])
    if not result["complete"]:
        return {"left_policy": left, "right_policy": right, "seed": seed, "failed": result["stopped"]}
    return {
        **_side(result, 0, left),
        **_side(result, 1, right),
        "seed": seed,
        "sim_seconds": result["sim_time"],
        "game_seconds": result["game_time"],
        "wall_seconds": time.perf_counter() - start,
        "versions": json.dumps(provenance(), sort_keys=True),
        "config": json.dumps({**cfg.constants(), "seed": seed, "physics": cfg.physics, **settings.as_dict()}),
        "replay": settings.replay(left, right, seed),
    }


# ---------------------------------------------------------------------- the results file
COLUMNS = (
    "left_policy",
    "right_policy",
    "seed",
    *(f"{s}_{k}" for s in ("left", "right") for k in ("goals", "shots", "passes_tried", "passes_completed")),
    "left_possession",
    "right_possession",
    "left_localization_error",
    "right_localization_error",
    "sim_seconds",
    "game_seconds",
    "wall_seconds",
    "versions",
    "config",
    "replay",
)


def read_results(path: Path) -> list[dict]:
    """The rows of a results file (none if it does not exist), or ValueError if it is not one."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    if not path.exists():
        return []
    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowInvalid) as e:
        raise ValueError(f"{path} is not a tournament's results file: {e}") from None
    missing = [c for c in COLUMNS if c not in table.column_names]
    if missing:
        raise ValueError(f"{path} lacks the columns {missing} of a tournament's results")
    return table.to_pylist()


def _write_results(path: Path, rows: list[dict]) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    table = pa.Table.from_pylist([{c: r[c] for c in COLUMNS} for r in rows])
    write_file(path, lambda tmp: pq.write_table(table, tmp), "results")


def _key(row: dict) -> tuple[str, str, int]:
    return row["left_policy"], row["right_policy"], int(row["seed"])


def _job_key(job: tuple) -> tuple[str, str, int]:
    return job[0][0], job[1][0], job[2]


def _spec(name: str) -> str:
    """What a worker builds the policy `name` from: a policy file by its absolute path (a worker may
    start in another directory)."""
    path, sep, cls = name.rpartition(":")
    return f"{Path(path).resolve()}:{cls}" if sep and path.endswith(".py") else name


def _check_settings(folder: Path, settings: Settings) -> None:
    """Write the settings to a new tournament folder, or check that an old one's are the same."""
    path = folder / SETTINGS
    wanted = settings.as_dict()
    if path.exists():
        try:
            held = json.loads(path.read_text())["settings"]
        except (OSError, ValueError, KeyError, TypeError) as e:
            raise ValueError(f"{path} is not a tournament's settings file: {e}") from None
        if held != wanted:
            diff = ", ".join(f"{k} {held.get(k)!r} there, {v!r} now" for k, v in wanted.items() if held.get(k) != v)
            raise ValueError(f"{folder} holds a tournament played with other settings ({diff}): give another --out")
    else:
        write_text(path, json.dumps({"settings": wanted}, indent=2) + "\n", "settings")


# ---------------------------------------------------------------------- running one
def run_tournament(
    policies: Sequence[str],
    seeds: Sequence[int],
    settings: Settings,
    out: str | Path,
    on=None,
    progress: bool = True,
) -> dict:
    """Play the matches of the round robin that `out` lacks on the backend `on` (default: local, one
    worker per core), writing each finished row; then the report of every row of these policies and
    seeds. `stopped` says whether Ctrl-C or SIGTERM ended it early (the rows played so far are kept and
    reported)."""
    from .parallel import Local

    folder = output_dir(out, "--out")
    _check_settings(folder, settings)
    path = folder / RESULTS
    rows = read_results(path)
    have = {_key(r) for r in rows}
    specs = {p: _spec(p) for p in policies}
    jobs = [
        ((a, specs[a]), (b, specs[b]), s, settings.as_dict())
        for a, b, s in schedule(policies, seeds)
        if (a, b, s) not in have
    ]
    on = on or Local()
    failures, retries, stopped, added = [], [], None, 0
    written, saved = -math.inf, len(rows)  # when the file was last written, and with how many rows
    start = time.perf_counter()
    bar = _bar(len(jobs), on, progress)

    def tick():
        if bar is not None:
            bar.set_postfix_str(f"failed {len(failures)}", refresh=False)
            bar.update()

    def retried(i, why):  # its worker died: the backend plays it again
        retries.append((_job_key(jobs[i]), why))

    def lost(i, why):  # its worker died on every attempt
        left, right, seed = _job_key(jobs[i])
        failures.append({"left_policy": left, "right_policy": right, "seed": seed, "failed": why})
        tick()

    try:
        with closing(on.imap(play_match, jobs, retried, lost)) as results:
            for _, row in results:
                if "failed" in row:
                    failures.append(row)
                elif _key(row) not in have:  # never counted twice
                    have.add(_key(row))
                    rows.append(row)
                    added += 1
                    if time.perf_counter() - written >= WRITE_EVERY:
                        _write_results(path, rows)
                        written, saved = time.perf_counter(), len(rows)
                tick()
    except KeyboardInterrupt as e:
        stopped = str(e) or "interrupted"
    finally:
        if len(rows) > saved:  # what finished since the last write, also on Ctrl-C or an error
            _write_results(path, rows)
        if bar is not None:
            bar.close()
    wanted = set(schedule(policies, seeds))
    played = sorted(
        (r for r in rows if _key(r) in wanted), key=_key
    )  # the analysis is the same whatever finished first
    result = {
        "out": str(folder),
        "results": str(path),
        "policies": list(policies),
        "seeds": [int(s) for s in seeds],
        "settings": settings.as_dict(),
        "backend": on.name,
        "workers": on.workers,
        "matches": len(wanted),
        "played_now": added,
        "rows": len(played),
        "missing": len(wanted) - len(played),
        "failures": [{k: f[k] for k in ("left_policy", "right_policy", "seed", "failed")} for f in failures],
        "retried": [{"match": list(m), "why": why} for m, why in retries],
        "wall_seconds": time.perf_counter() - start,
        "stopped": stopped,
        **analyse(played, policies),
    }
    result["report"] = str(write_text(folder / REPORT, report_html(result, played), "report"))
    return result


def _bar(total: int, on, progress: bool):
    """A tqdm bar on stderr: matches done, the ETA, failures."""
    if not progress:
        return None
    from tqdm import tqdm

    return tqdm(total=total, unit="match", desc=f"{on.name} x{on.workers}", file=sys.stderr, dynamic_ncols=True)


# ---------------------------------------------------------------------- the analysis
def bradley_terry(
    left: np.ndarray, right: np.ndarray, score: np.ndarray, weight: np.ndarray, n: int, prior_sd: float = PRIOR_SD
) -> np.ndarray:
    """Strengths (n,) in logits maximising sum w [s log p + (1 - s) log (1 - p)] - |theta|^2 / (2 prior_sd^2),
    p = sigmoid(theta_left - theta_right): Bradley-Terry with a draw (s = 0.5) as half a win, by Newton's
    method (the objective is strictly concave). Centred on their mean."""
    theta = np.zeros(n)
    A = np.zeros((len(score), n))
    A[np.arange(len(score)), left] += 1.0
    A[np.arange(len(score)), right] -= 1.0
    for _ in range(100):
        p = 1.0 / (1.0 + np.exp(-(A @ theta)))
        grad = A.T @ (weight * (score - p)) - theta / prior_sd**2
        hess = (A.T * (weight * p * (1 - p))) @ A + np.eye(n) / prior_sd**2
        step = np.linalg.solve(hess, grad)
        theta += step
        if np.abs(step).max() < 1e-10:
            break
    return theta - theta.mean()


def _t95(k: int) -> float:
    from scipy.stats import t

    return float(t.ppf(0.975, k))


def _seed_mean(values: np.ndarray, seed_of: np.ndarray, seeds: int) -> tuple[float, list[float] | None, int]:
    """The mean over seeds of each seed's mean of `values` (one per match; a seed's matches are its two
    sides), its 95 % t interval over the seeds (None for one seed), and how many seeds."""
    counts = np.bincount(seed_of, minlength=seeds)
    sums = np.bincount(seed_of, values, minlength=seeds)
    per_seed = sums[counts > 0] / counts[counts > 0]
    m, k = float(per_seed.mean()), len(per_seed)
    half = _t95(k - 1) * per_seed.std(ddof=1) / math.sqrt(k) if k > 1 else None
    return m, None if half is None else [m - half, m + half], k


def analyse(rows: list[dict], policies: Sequence[str]) -> dict:
    """Ratings, goal differences, goals a match, goals and shots, and pass completion differences per
    pairing, and pass completion per policy, with their intervals."""
    names = list(policies)
    if not rows:
        return {"ratings": {}, "pairings": [], "passing": {}}
    index = {p: k for k, p in enumerate(names)}
    left = np.array([index[r["left_policy"]] for r in rows])
    right = np.array([index[r["right_policy"]] for r in rows])
    goals = np.array([r["left_goals"] - r["right_goals"] for r in rows], float)  # the left side's goal difference
    scored = np.array([[r["left_goals"], r["right_goals"]] for r in rows], int)
    shots = np.array([[r["left_shots"], r["right_shots"]] for r in rows], int)
    score = 0.5 * (np.sign(goals) + 1)  # the left side's score: 1 a win, 0.5 a draw, 0 a loss
    seeds = sorted({int(r["seed"]) for r in rows})
    seed_of = np.searchsorted(seeds, [int(r["seed"]) for r in rows])
    n = len(names)
    tried = np.zeros((len(rows), n))
    done = np.zeros((len(rows), n))
    for k, r in enumerate(rows):
        for side, idx in (("left", left[k]), ("right", right[k])):
            tried[k, idx] += r[f"{side}_passes_tried"]
            done[k, idx] += r[f"{side}_passes_completed"]

    def estimates(weight):
        theta = bradley_terry(left, right, score, weight, n)
        t, d = weight @ tried, weight @ done
        with np.errstate(invalid="ignore", divide="ignore"):
            return theta * ELO, np.where(t > 0, d / np.maximum(t, 1), np.nan)

    elo, completion = estimates(np.ones(len(rows)))
    rng = stream(0, "tournament-bootstrap")
    boot_elo, boot_pass = [], []
    for _ in range(BOOTSTRAP):
        counts = np.bincount(rng.integers(0, len(seeds), len(seeds)), minlength=len(seeds))
        e, c = estimates(counts[seed_of].astype(float))
        boot_elo.append(e)
        boot_pass.append(c)
    lo_e, hi_e = np.percentile(boot_elo, [2.5, 97.5], axis=0)
    boot_pass = np.array(boot_pass)
    lo_p, hi_p = np.full(n, np.nan), np.full(n, np.nan)
    for k in range(
        n
    ):  # a policy that never passes has no interval; one that rarely does, over the resamples it passes in
        ok = np.isfinite(boot_pass[:, k])
        if ok.any():
            lo_p[k], hi_p[k] = np.percentile(boot_pass[ok, k], [2.5, 97.5])
    ratings = {}
    for k, p in enumerate(names):
        mine = (left == k) | (right == k)
        won = ((left == k) & (score == 1)) | ((right == k) & (score == 0))
        lost = ((left == k) & (score == 0)) | ((right == k) & (score == 1))
        ratings[p] = {
            "elo": float(elo[k]),
            "ci": [float(lo_e[k]), float(hi_e[k])],
            "matches": int(mine.sum()),
            "won": int(won.sum()),
            "drawn": int((mine & (score == 0.5)).sum()),
            "lost": int(lost.sum()),
        }
    passing = {
        p: {
            "completion": None if math.isnan(completion[k]) else float(completion[k]),
            "ci": None if math.isnan(completion[k]) else [float(lo_p[k]), float(hi_p[k])],
            "tried": int(tried[:, k].sum()),
            "completed": int(done[:, k].sum()),
        }
        for k, p in enumerate(names)
    }
    pairings = []
    for a in range(n):
        for b in range(a + 1, n):
            pair = ((left == a) & (right == b)) | ((left == b) & (right == a))
            if not pair.any():
                continue
            a_left = left[pair] == a
            signed = np.where(a_left, goals[pair], -goals[pair])  # A's goals minus B's
            m, ci, k = _seed_mean(signed, seed_of[pair], len(seeds))
            per_match, per_match_ci, _ = _seed_mean(scored[pair].sum(axis=1).astype(float), seed_of[pair], len(seeds))
            order = np.where(a_left[:, None], [0, 1], [1, 0])  # A's column, then B's
            a_b_goals = np.take_along_axis(scored[pair], order, axis=1)
            a_b_shots = np.take_along_axis(shots[pair], order, axis=1)
            a_score = np.where(a_left, score[pair], 1 - score[pair])
            # A's pass completion minus B's, over all their matches, paired: each resample of the seeds for both
            passes = None
            if not (math.isnan(completion[a]) or math.isnan(completion[b])):
                diff = boot_pass[:, a] - boot_pass[:, b]
                diff = diff[np.isfinite(diff)]
                passes = {
                    "difference": float(completion[a] - completion[b]),
                    "ci": [float(v) for v in np.percentile(diff, [2.5, 97.5])],
                }
            pairings.append(
                {
                    "a": names[a],
                    "b": names[b],
                    "goal_difference": m,
                    "ci": ci,
                    "seeds": k,
                    "goals_per_match": per_match,
                    "goals_per_match_ci": per_match_ci,
                    "goals": a_b_goals.sum(axis=0).tolist(),
                    "shots": a_b_shots.sum(axis=0).tolist(),
                    "matches_with_a_shot": (a_b_shots > 0).sum(axis=0).tolist(),
                    "a_won": int((a_score == 1).sum()),
                    "drawn": int((a_score == 0.5).sum()),
                    "b_won": int((a_score == 0).sum()),
                    "pass_completion_difference": passes,
                }
            )
    return {"ratings": ratings, "pairings": pairings, "passing": passing}


# ---------------------------------------------------------------------- the report
def _pm(value: float, digits: int = 0, width: int = 0) -> str:
    """`value` with its sign, `digits` decimals, right-aligned in `width`; what rounds to zero is +0."""
    text = f"{value:+.{digits}f}"
    if float(text) == 0:
        text = "+" + text[1:]
    return f"{text:>{width}s}"


def headline(result: dict) -> str:
    """One line: how many matches of what, played how."""
    s = result["settings"]
    return (
        f"{result['rows']} of {result['matches']} matches ({len(result['policies'])} policies, seeds "
        f"{result['seeds'][0]}-{result['seeds'][-1]}, {s['players']} v {s['players']}, 2 x {s['half']:g} s), "
        f"{result['played_now']} played now in {result['wall_seconds']:.0f} s "
        f"on {result['backend']} x{result['workers']}"
        + (f"; stopped: {result['stopped']}" if result["stopped"] else "")
    )


def report(result: dict) -> str:
    """The ratings, the pairings and pass completion as text for the terminal."""
    lines = [headline(result)]
    lines.append(
        f"\n{'policy':16s} {'Elo':>6s} {'95 % interval':>17s} {'W':>4s} {'D':>4s} {'L':>4s}   passes completed"
    )
    order = sorted(result["ratings"], key=lambda p: -result["ratings"][p]["elo"])
    for p in order:
        r, q = result["ratings"][p], result["passing"][p]
        passes = (
            f"{100 * q['completion']:5.1f} % [{100 * q['ci'][0]:.1f}, {100 * q['ci'][1]:.1f}] of {q['tried']}"
            if q["completion"] is not None
            else "    - (no pass tried)"
        )
        lines.append(
            f"{p:16s} {_pm(r['elo'], 0, 6)} [{_pm(r['ci'][0], 0, 6)}, {_pm(r['ci'][1], 0, 6)}] "
            f"{r['won']:4d} {r['drawn']:4d} "
            f"{r['lost']:4d}   {passes}"
        )
    if result["pairings"]:
        lines.append(f"\n{'pairing':34s} {'goal difference':>15s} {'95 % interval':>17s}   A won / drawn / B won")
        for q in result["pairings"]:
            ci = f"[{_pm(q['ci'][0], 2, 6)}, {_pm(q['ci'][1], 2, 6)}]" if q["ci"] else f"{'-':>17s}"
            pair = f"{q['a']} - {q['b']}"
            lines.append(
                f"{pair:34s} {_pm(q['goal_difference'], 2, 15)} {ci}   {q['a_won']} / {q['drawn']} / {q['b_won']}"
            )
        lines.append(
            f"\n{'pairing':34s} {'goals a match':>13s} {'95 % interval':>15s} {'goals A : B':>12s} "
            f"{'shots A : B':>12s}   matches A / B shot in"
        )
        for q in result["pairings"]:
            g = q["goals_per_match_ci"]
            ci = f"[{g[0]:5.2f}, {g[1]:5.2f}]" if g else "-"
            pair = f"{q['a']} - {q['b']}"
            (ga, gb), (sa, sb), (ma, mb) = q["goals"], q["shots"], q["matches_with_a_shot"]
            lines.append(
                f"{pair:34s} {q['goals_per_match']:13.2f} {ci:>15s} {f'{ga} : {gb}':>12s} "
                f"{f'{sa} : {sb}':>12s}   {ma} / {mb}"
            )
        lines.append(f"\n{'pairing':34s} {'passes completed, A - B':>24s} {'95 % interval':>17s}")
        for q in result["pairings"]:
            d = q["pass_completion_difference"]
            pair = f"{q['a']} - {q['b']}"
            if d is None:
                lines.append(f"{pair:34s} {'- (one never passed)':>24s}")
            else:
                lo, hi = (_pm(100 * v, 1, 6) for v in d["ci"])
                lines.append(f"{pair:34s} {_pm(100 * d['difference'], 1, 17)} points [{lo}, {hi}]")
    for f in result["failures"]:
        lines.append(f"failed: {f['left_policy']} - {f['right_policy']}, seed {f['seed']}: {f['failed']}")
    lines.append(f"\nresults: {result['results']}\nreport: {result['report']}")
    return "\n".join(lines)


def _svg(result: dict) -> str:
    """The ratings with their intervals as an inline SVG chart."""
    ratings = result["ratings"]
    if not ratings:
        return ""
    order = sorted(ratings, key=lambda p: -ratings[p]["elo"])
    lo = min(r["ci"][0] for r in ratings.values())
    hi = max(r["ci"][1] for r in ratings.values())
    lo, hi = min(lo, -50.0), max(hi, 50.0)
    width, left, row = 640, 170, 28

    def x(v):
        return left + (v - lo) / (hi - lo) * (width - left - 20)

    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{row * len(order) + 30}">']
    parts.append(f'<line x1="{x(0):.1f}" y1="0" x2="{x(0):.1f}" y2="{row * len(order)}" stroke="#999"/>')
    for k, p in enumerate(order):
        r, y = ratings[p], row * k + row / 2
        parts.append(f'<text x="4" y="{y + 4:.0f}" font-size="13">{html.escape(p)}</text>')
        parts.append(
            f'<line x1="{x(r["ci"][0]):.1f}" y1="{y:.0f}" x2="{x(r["ci"][1]):.1f}" y2="{y:.0f}" '
            'stroke="#36c" stroke-width="3"/>'
        )
        parts.append(f'<circle cx="{x(r["elo"]):.1f}" cy="{y:.0f}" r="5" fill="#036"/>')
    parts.append(
        f'<text x="{x(0):.1f}" y="{row * len(order) + 20}" font-size="12" text-anchor="middle">'
        "0 (the mean policy)</text>"
    )
    parts.append("</svg>")
    return "".join(parts)


def report_html(result: dict, rows: list[dict]) -> str:
    """A self-contained HTML page: the ratings (a chart and a table), the pairing matrix of mean goal
    differences, pass completion, and every match with the command that replays it."""
    e = html.escape
    names = result["policies"]
    pair = {(q["a"], q["b"]): q for q in result["pairings"]}
    out = [
        "<!doctype html><html><head><meta charset='utf-8'><title>soccer3d tournament</title>",
        "<style>body{font-family:sans-serif;margin:2em}td,th{padding:3px 8px;text-align:right}"
        "td:first-child,th:first-child{text-align:left}table{border-collapse:collapse}tr:nth-child(even){background:#f3f3f3}"
        "code{font-size:12px}</style></head><body>",
        f"<h1>Tournament: {e(', '.join(names))}</h1>",
        f"<p>{e(headline(result))}</p>",
        "<h2>Ratings</h2><p>Bradley-Terry (a draw counts half a win), Elo points about the mean policy; "
        f"95 % intervals by a bootstrap over seeds ({BOOTSTRAP} resamples).</p>",
        _svg(result),
        "<table><tr><th>policy</th><th>Elo</th><th>95 % interval</th><th>won</th><th>drawn</th><th>lost</th>"
        "<th>passes completed</th><th>95 % interval</th><th>tried</th></tr>",
    ]
    for p in sorted(result["ratings"], key=lambda p: -result["ratings"][p]["elo"]):
        r, q = result["ratings"][p], result["passing"][p]
        comp = "-" if q["completion"] is None else f"{100 * q['completion']:.1f} %"
        ci = "-" if q["ci"] is None else f"{100 * q['ci'][0]:.1f} - {100 * q['ci'][1]:.1f} %"
        out.append(
            f"<tr><td>{e(p)}</td><td>{_pm(r['elo'])}</td><td>{_pm(r['ci'][0])} .. {_pm(r['ci'][1])}</td>"
            f"<td>{r['won']}</td><td>{r['drawn']}</td><td>{r['lost']}</td><td>{comp}</td><td>{ci}</td><td>{q['tried']}</td></tr>"
        )
    out.append(
        "</table><h2>Pairings</h2><p>Row minus column: mean goal difference per seed over both sides, "
        "with its 95 % t interval over seeds.</p><table><tr><th></th>"
    )
    out += [f"<th>{e(b)}</th>" for b in names] + ["</tr>"]
    for a in names:
        out.append(f"<tr><td>{e(a)}</td>")
        for b in names:
            q, sign = (pair.get((a, b)), 1) if (a, b) in pair else (pair.get((b, a)), -1)
            if a == b or q is None:
                out.append("<td></td>")
                continue
            ci = ""
            if q["ci"] is not None:
                lo, hi = q["ci"] if sign > 0 else (-q["ci"][1], -q["ci"][0])
                ci = f"<br><small>{_pm(lo, 2)} .. {_pm(hi, 2)}</small>"
            out.append(f"<td>{_pm(sign * q['goal_difference'], 2)}{ci}</td>")
        out.append("</tr>")
    out.append(
        "</table><h2>Goals and shots</h2><p>Goals a match per seed over both sides, with its 95 % t interval "
        "over seeds; goals, shots and the matches each side shot in, A's first.</p><table><tr><th>A</th><th>B</th>"
        "<th>goals a match</th><th>95 % interval</th><th>goals</th><th>shots</th><th>matches with a shot</th></tr>"
    )
    for q in result["pairings"]:
        ci = "-" if q["goals_per_match_ci"] is None else "{:.2f} .. {:.2f}".format(*q["goals_per_match_ci"])
        out.append(
            f"<tr><td>{e(q['a'])}</td><td>{e(q['b'])}</td><td>{q['goals_per_match']:.2f}</td><td>{ci}</td>"
            f"<td>{q['goals'][0]} : {q['goals'][1]}</td><td>{q['shots'][0]} : {q['shots'][1]}</td>"
            f"<td>{q['matches_with_a_shot'][0]} / {q['matches_with_a_shot'][1]}</td></tr>"
        )
    out.append(
        "</table><h2>Matches</h2><table><tr><th>left</th><th>right</th><th>seed</th><th>score</th>"
        "<th>shots</th><th>passes</th><th>replay</th></tr>"
    )
    for r in sorted(rows, key=lambda r: (r["seed"], r["left_policy"], r["right_policy"])):
        out.append(
            f"<tr><td>{e(r['left_policy'])}</td><td>{e(r['right_policy'])}</td><td>{r['seed']}</td>"
            f"<td>{r['left_goals']} : {r['right_goals']}</td><td>{r['left_shots']} : {r['right_shots']}</td>"
            f"<td>{r['left_passes_completed']}/{r['left_passes_tried']} : "
            f"{r['right_passes_completed']}/{r['right_passes_tried']}</td>"
            f"<td><code>{e(r['replay'])}</code></td></tr>"
        )
    out.append("</table></body></html>\n")
    return "\n".join(out)
