"""`soccer <command>`: matches, scenarios, experiments, the coefficient fit, benchmarks and the scene's
MJCF. Exit status: 0 done; 1 the simulation failed (its log is kept, marked incomplete); 2 bad input
or a file that cannot be read or written (one line on stderr, nothing written); 3 a team policy failed
during the match (one line naming it and the cycle; the log and recording kept, marked incomplete);
130 / 143 stopped by Ctrl-C / SIGTERM (the log is kept, marked incomplete). `--debug` (or SOCCER3D_DEBUG=1)
adds the traceback behind an error. Every command runs in the portable mode
(`soccer.portable`: the same seed gives the same game on every x86-64 CPU) unless given `--native`."""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from pathlib import Path

from .. import portable
from ..protocol.constants import in_range
from ..protocol.field import Field
from ..provenance import describe, provenance
from ..seeding import check_seed
from ..sim.config import PHYSICS, GameConfig, parse_field
from .files import Terminated, output_dir, output_path, stop_once


# ---------------------------------------------------------------------- option types
def _type(convert):
    """An argparse type from a function that raises ValueError with a message."""

    def parse(text: str):
        try:
            return convert(text)
        except ValueError as e:
            raise argparse.ArgumentTypeError(str(e)) from None

    parse.__name__ = convert.__name__
    return parse


def _number(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise ValueError(f"not a number: {text!r}") from None


def _ranged(what: str, lo: float, hi: float, unit: str = ""):
    return _type(lambda text: in_range(what, _number(text), lo, hi, unit))


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise ValueError(f"seed must be a non-negative integer, got {text!r}") from None
    return check_seed(value)


def _seeds(text: str) -> list[int]:
    from .tournament import parse_seeds

    return parse_seeds(text)


def _players(text: str) -> int:
    return in_range("--players", _number(text), 1, 11, integer=True)


def _port(text: str) -> int:
    return in_range("port", _number(text), 0, 65535, integer=True)


def _unum(text: str) -> int:
    return in_range("--unum", _number(text), 0, 11, integer=True)


LIVE_PORT = 9876  # rerun's own default port


def _live_arg(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--live",
        type=_type(_port),
        nargs="?",
        const=LIVE_PORT,
        default=None,
        metavar="PORT",
        help="stream the recording to rerun viewers as it plays: watch with rerun --connect "
        f"rerun+http://127.0.0.1:PORT/proxy (PORT default {LIVE_PORT})",
    )


def _backend_args(p: argparse.ArgumentParser, what: str) -> None:
    from .parallel import BACKENDS

    p.add_argument(
        "--backend",
        choices=BACKENDS,
        default="local",
        help=f"what runs the {what}: local, processes on this machine (default), or ray, Ray tasks on a "
        "local Ray instance or the cluster of --address (the dist extra)",
    )
    p.add_argument(
        "--address",
        default=None,
        metavar="ADDR",
        help="with --backend ray: the address of a running Ray cluster (e.g. 10.0.0.1:6379, or auto)",
    )
    p.add_argument(
        "--workers",
        type=_type(lambda t: in_range("--workers", _number(t), 1, 256, integer=True)),
        default=None,
        help=f"{what} at once, 1-256 (default: one per core, or the cluster's CPUs)",
    )


def _matches_args(p: argparse.ArgumentParser, policies: str) -> None:
    """The options of many matches (tournament, harvest): the policies, the seeds, the game and the backend."""
    p.add_argument("--policies", required=True, metavar="P,P,...", help=policies)
    p.add_argument(
        "--seeds",
        type=_type(_seeds),
        required=True,
        metavar="N|A:B",
        help="the seeds: N for 0 .. N-1, A:B for A .. B-1",
    )
    p.add_argument(
        "--half",
        type=_ranged("--half", 0.01, 3600.0, "s"),
        default=300.0,
        help="game time of each of the two halves, 0.01-3600 s (default 300)",
    )
    p.add_argument("--players", type=_type(_players), default=11, help="players a side, 1-11 (default 11)")
    _game_args(p, seed=False)
    _backend_args(p, "matches")


def _file(what: str):
    return _type(lambda text: output_path(text, what))


def _folder(text: str) -> Path:
    path = Path(text)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{path} exists and is not a directory")
    return path


def _game_args(p: argparse.ArgumentParser, seed: bool = True) -> None:
    if seed:
        p.add_argument("--seed", type=_type(_seed), default=0, help="seed of every random draw (default 0)")
    p.add_argument(
        "--field",
        type=_type(parse_field),
        default=None,
        metavar="LxW",
        help="fix the field size in m, e.g. 105x68: length 90-120, width 45-90 (default: drawn from "
        "the seed in [100, 110.9] x [64, 75.9])",
    )
    p.add_argument(
        "--ball-mass",
        type=_type(_number),
        default=None,
        metavar="KG",
        help="fix the ball mass in kg, 0.2-2 (default: drawn from the seed in [0.41, 0.45])",
    )
    p.add_argument(
        "--goal-height",
        type=_type(_number),
        default=2.0,
        metavar="M",
        help="goal height in m, 0.5-5 (default 2.0, the paper's; the 2006 server's was 1.6)",
    )
    p.add_argument(
        "--physics",
        choices=PHYSICS,
        default="event",
        help="event: contact-free stretches in closed form, MuJoCo where a contact could begin (default); "
        "mujoco: MuJoCo's steps throughout (the reference)",
    )


def _config(args) -> GameConfig:
    return GameConfig.draw(
        args.seed,
        field_size=args.field,
        ball_mass=args.ball_mass,
        field=Field(goal_height=args.goal_height),
        physics=args.physics,
    )


def _human(value):
    """A value for people: floats to 6 significant digits, recursively."""
    if isinstance(value, float):
        return float(f"{value:.6g}")
    if isinstance(value, dict):
        return {k: _human(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_human(v) for v in value]
    return value


def _json(result: dict) -> None:
    """The result as JSON, with what made it (`soccer.provenance`) under `versions`."""
    print(json.dumps({**result, "versions": provenance()}, indent=2))


def _print(result: dict, as_json: bool) -> None:
    if as_json:
        _json(result)
    else:
        for k, v in result.items():
            print(f"{k}: {_human(v)}")


# ---------------------------------------------------------------------- commands
def cmd_match(args) -> int:
    from ..agent.teams import PolicyError
    from .match import build_teams, match_config, match_summary, run_match

    if args.log is not None and args.log == args.rrd:  # both already resolved through links and ./
        raise ValueError(f"--log and --rrd name the same file {args.log}: give two files")
    cfg = match_config(args.half, _config(args))
    # a policy that cannot be loaded, built or joined fails before anything is written
    try:
        teams = build_teams(cfg, args.left, args.right)
    except PolicyError as e:
        raise ValueError(str(e)) from e
    result = run_match(
        cfg, args.left, args.right, args.players, args.log, args.rrd, not args.quiet, teams=teams, live=args.live
    )
    if args.json:
        _json(result)
    else:
        print(match_summary(result))
    return _exit_status(result, "match")


def _exit_status(result: dict, command: str) -> int:
    """The exit status of a played game's result (see the module's docstring)."""
    if result["complete"]:
        return 0
    if result["failed"] == "policy":
        print(
            f"soccer {command}: error: {result['stopped']}; the log and recording keep what was played", file=sys.stderr
        )
        return 3
    return {"terminated": 143, "interrupted": 130}.get(result["stopped"], 1)


def cmd_serve(args) -> int:
    from ..server.server import Server
    from .match import match_config, match_summary

    if args.log is not None and args.log == args.rrd:
        raise ValueError(f"--log and --rrd name the same file {args.log}: give two files")
    cfg = match_config(args.half, _config(args))
    server = Server(
        cfg,
        args.players_per_team,
        args.host,
        args.port,
        args.monitor_port,
        sync=args.sync,
        realtime=args.realtime,
        deadline=args.deadline,
        token=args.trainer_token,
    )
    agents, monitor = server.ports
    server.say(
        f"agents on {args.host}:{agents}, monitor on {args.host}:{monitor}; trainer token {server.token}; "
        f"waiting for {args.players_per_team} a side"
    )
    result = server.run(args.log, args.rrd, progress=not args.quiet, live=args.live)
    if args.json:
        _json(result)
    else:
        print(match_summary(result))
        print("  server: " + ", ".join(f"{k} {v}" for k, v in result["server"].items()))
    return _exit_status(result, "serve")


def cmd_agent(args) -> int:
    from ..agent.teams import PolicyError
    from ..server.agent import run_agent

    try:
        result = run_agent(args.policy, args.team, args.unum, args.host, args.port, args.seed)
    except PolicyError as e:
        print(f"soccer agent: error: {e}", file=sys.stderr)
        return 3
    if not args.quiet:
        print(
            f"soccer agent: {args.team} {result['unum']} played {result['cycles']} cycles, "
            f"{result['cpu_ms_per_cycle']:.2f} ms of CPU a cycle",
            file=sys.stderr,
        )
    return 0


def cmd_team(args) -> int:
    from ..server.agent import run_team

    return run_team(args.policy, args.team, args.players, args.host, args.port, args.seed)


def _results_only():
    """Inside the block, what else prints to stdout goes to stderr: Ray's driver thread prints its notes
    (a worker lost, ...) there while matches play, and stdout carries the command's result alone."""
    return contextlib.redirect_stdout(sys.stderr)


@contextlib.contextmanager
def _backend(args):
    """The backend the options name (`--backend`, `--workers`, `--address`), closed after the block."""
    from .parallel import backend

    with _results_only():
        on = backend(args.backend, args.workers, args.address)
    try:
        yield on
    finally:
        with _results_only():
            on.close()


def _settings(args):
    """The `Settings` of a tournament's or a harvest's matches, from their options."""
    from .tournament import Settings

    return Settings(
        half=args.half,
        players=args.players,
        physics=args.physics,
        field_size=args.field,
        ball_mass=args.ball_mass,
        goal_height=args.goal_height,
    )


def cmd_tournament(args) -> int:
    from .tournament import parse_policies, report, run_tournament

    policies = parse_policies(args.policies)
    settings = _settings(args)
    with _backend(args) as on, _results_only():
        result = run_tournament(policies, args.seeds, settings, args.out, on, progress=not args.quiet)
    if args.json:
        _json(result)
    else:
        print(report(result))
    if result["stopped"]:
        return {"terminated": 143}.get(result["stopped"], 130)
    return 1 if result["failures"] else 0


def cmd_train(args) -> int:
    from .harvest import train

    result = train(args.episodes, args.models, args.seed, lanes=args.lanes)
    if args.json:
        _json(result)
        return 0
    outcomes = ", ".join(f"{k} {v}" for k, v in result["outcomes"].items())
    print(f"{result['examples']} examples ({outcomes})")
    for f in result["models"]:
        print("model:", f)
    return 0


def cmd_harvest(args) -> int:
    from .harvest import harvest
    from .tournament import parse_policies

    policies = parse_policies(args.policies, least=1)
    settings = _settings(args)
    with _backend(args) as on, _results_only():
        result = harvest(policies, args.seeds, settings, args.out, on)
    if args.json:
        _json(result)
    else:
        for policy, r in result["policies"].items():
            share = "-" if r["success"] is None else f"{100 * r['success']:.1f} %"
            ended = ", ".join(f"{k} {v}" for k, v in sorted(r["ended"].items()))
            print(f"{policy}: {r['passes']} passes in {r['matches']} matches, SUCCESS {share} ({ended})")
        for f in result["failures"]:
            print(f"failed: {f['policy']}, seed {f['seed']}: {f['failed']}")
        print(f"{result['rows']} rows: {result['out']}")
    return 1 if result["failures"] else 0


def cmd_scenario(args) -> int:
    from . import scenarios

    cfg = _config(args)
    if args.name == "sprint":
        path = scenarios.sprint(args.out, cfg, seconds=args.seconds or 5.0)
    else:
        path = scenarios.kick(
            args.out, cfg, power=args.power, elevation_deg=args.elevation, seconds=args.seconds or 10.0
        )
    _print({"scenario": args.name, "log": str(path), "seed": args.seed}, args.json)
    return 0


def cmd_bench(args) -> int:
    from .bench import (
        bench_decision,
        bench_localization,
        bench_match,
        bench_rl,
        bench_server,
        bench_tournament,
        bench_world,
    )

    if args.seconds is not None and args.what not in ("world", "match", "tournament", "rl", "server"):
        raise ValueError(
            f"--seconds applies to bench world, match, tournament, rl and server, not to bench {args.what}"
        )
    if args.workers is not None and args.what not in ("world", "tournament"):
        raise ValueError(f"--workers applies to bench world and tournament, not to bench {args.what}")
    if args.what == "world":
        import importlib.util

        if importlib.util.find_spec("dm_control") is None:
            raise ValueError(
                "bench world measures dm_control's soccer beside the world: install the bench extra "
                "(`make bench` does, or `pip install -e '.[bench]'`)"
            )
    if args.what == "match":
        _print(bench_match(half=(args.seconds or 600.0) / 2, seed=args.seed), args.json)
    elif args.what == "server":
        _print(bench_server(seconds=args.seconds or 60.0, seed=args.seed), args.json)
    elif args.what == "world":
        _print(bench_world(seconds=args.seconds or 20.0, seed=args.seed, workers=args.workers or 1), args.json)
    elif args.what == "tournament":
        _print(bench_tournament(game_seconds=args.seconds or 60.0, workers=args.workers or 2), args.json)
    elif args.what == "localization":
        _print(bench_localization(seed=args.seed), args.json)
    elif args.what == "rl":
        _print(bench_rl(seconds=args.seconds or 60.0, seed=args.seed), args.json)
    else:
        _print(bench_decision(seed=args.seed), args.json)
    return 0


def cmd_fit(args) -> int:
    from .fit import fit_logs

    result = fit_logs(args.logs)
    if args.json:
        _json(result)
        return 0
    for name in ("F_dmax", "xi_A", "F_kmax", "xi_B"):
        v, paper, ci = result[name], result["paper"][name], result.get(name + "_ci")
        if v is None:
            text = "not fitted"
        else:
            band = f"95 % interval [{ci[0]:.6g}, {ci[1]:.6g}]" if ci else "no interval"
            text = f"{v:.6g}  {band}   (paper {paper:g}, {100 * (v / paper - 1):+.3f} %)"
        print(f"{name:7s} {text}")
    print("segments:", result["segments"])
    for log, made in zip(result["logs"], result["log_versions"]):
        print(f"log {log}: " + (describe(made) if made else "made before logs named their versions"))
    for note in result["notes"]:
        print("note:", note)
    return 0


def cmd_experiment(args) -> int:
    if args.name == "motion":
        if args.backend != "local" or args.address is not None or args.workers is not None:
            raise ValueError("--backend, --address and --workers apply to experiment passing and localization")
        return _motion(args)
    with _backend(args) as on:
        return {"localization": _localization, "passing": _passing}[args.name](args, on)


def _passing(args, on) -> int:
    from .files import output_dir, write_text
    from .passing_experiment import load_episodes, passing_experiment, passing_table, save_episodes

    models_dir = output_dir(args.models, "--models") if args.models is not None else None
    training = load_episodes(args.episodes) if args.episodes is not None else None
    progress = None if args.json else (lambda text: print(f"  {text} ...", file=sys.stderr))
    with _results_only():
        result = passing_experiment(
            args.train,
            args.test,
            seed=args.seed,
            training=training,
            progress=progress,
            on=on,
            marking=args.marking,
        )
    X, y = result.pop("training")
    if args.save_episodes is not None:
        save_episodes(args.save_episodes, X, y, args.seed)
        result["episodes"] = str(args.save_episodes)
    models = result.pop("models")
    if models_dir is not None:
        result["model_files"] = [str(write_text(models_dir / f"{k}.json", v)) for k, v in models.items()]
    if args.json:
        _json(result)
        return 0
    print(passing_table(result))
    for f in result.get("model_files", []):
        print("model:", f)
    return 0


def _localization(args, on) -> int:
    from ..sim.config import GameConfig
    from .localization_experiment import localization_experiment, localization_table
    from .recording import Recording

    recording = None
    if args.rrd is not None:
        field = GameConfig.draw(0).field  # the recording shows seed 0
        recording = Recording(args.rrd, field, *field.landmarks())
    progress = None if args.json else (lambda k, n: print(f"  seed {k} of {n}", file=sys.stderr))
    try:
        with _results_only():
            result = localization_experiment(args.seeds, recording, progress, on)
    finally:
        if recording is not None:
            recording.close()
    if recording is not None:
        result["recording"] = str(recording.path)
    if args.json:
        _json(result)
        return 0
    print(localization_table(result))
    if recording is not None:
        print("recording:", recording.path)
    return 0


def _motion(args) -> int:
    from .motion_experiment import motion_experiment, motion_table, write_figures

    plots = output_dir(args.plots, "--plots") if args.plots is not None else None
    result = motion_experiment(seed=args.seed)
    table = dict(result.table)
    if plots is not None:
        table["figures"] = [str(p) for p in write_figures(result, plots)]
    if args.json:
        _json(table)
        return 0
    print(motion_table(table, args.seed))
    print("goto:", _human(table["goto"]))
    print("dribble:", _human(table["dribble"]))
    for f in table.get("figures", []):
        print("figure:", f)
    return 0


def cmd_soak(args) -> int:
    from .soak import soak

    result = soak(args.minutes, seed=args.seed, progress=not args.json)
    if args.json:
        _json(result)
    else:
        print(
            f"{result['minutes']:.1f} simulated minutes in {result['wall_seconds']:.0f} s ({result['games']} games): "
            + ", ".join(f"{k} {v}" for k, v in result["counts"].items())
        )
        for e in result["errors"]:
            print("error:", e)
    return 0 if not any(result["counts"].values()) else 1


def cmd_scene(args) -> int:
    from ..sim.roster import Roster
    from ..sim.scene import scene_xml
    from .files import write_text

    path = write_text(args.out, scene_xml(_config(args), Roster.full(args.left, args.right)), "--out")
    print(path)
    return 0


class _Parser(argparse.ArgumentParser):
    """argparse with the README's one-line errors: the usage is on --help."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class _Version(argparse.Action):
    """`--version`: the project's version and those of the libraries its numbers depend on."""

    def __call__(self, parser, namespace, values, option_string=None):
        p = provenance()
        lines = [f"soccer3d {p.pop('soccer3d')}"] + [f"{k} {v}" for k, v in p.items() if k != "cpu"]
        c = p["cpu"]
        lines.append(
            f"cpu {c['machine']}: "
            + (
                "portable mode (numpy at its baseline "
                + " ".join(c["numpy_baseline"])
                + f", OpenBLAS {c['openblas_kernel']}, glibc's generic libm)"
                if c["portable"]
                else "native (numpy dispatching to " + (" ".join(c["numpy_dispatched"]) or "its baseline") + ")"
            )
        )
        print("\n".join(lines))
        parser.exit()


def parser() -> argparse.ArgumentParser:
    p = _Parser(prog="soccer", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument(
        "--version",
        action=_Version,
        nargs=0,
        help="print the versions of soccer3d and of the libraries its games depend on, and the CPU mode",
    )
    p.add_argument("--debug", action="store_true", help="print the traceback behind an error (also SOCCER3D_DEBUG=1)")
    mode = p.add_mutually_exclusive_group()
    mode.add_argument(
        "--portable",
        dest="portable",
        action="store_true",
        default=True,
        help="compute in the portable mode: the same seed gives the same game on every x86-64 CPU (the default)",
    )
    mode.add_argument(
        "--native",
        dest="portable",
        action="store_false",
        help="let numpy, glibc and OpenBLAS pick their fastest code for this CPU: the same seed gives "
        "the same game on CPUs of this one's family only",
    )
    sub = p.add_subparsers(dest="command", required=True)

    m = sub.add_parser("match", help="play a headless match between two team policies")
    _game_args(m)
    for side, default in (("left", "fnb"), ("right", "gnb")):
        m.add_argument(
            f"--{side}",
            default=default,
            metavar="POLICY",
            help=f"the {side} team: fnb, gnb (the paper's agent passing by the Fuzzy or Gaussian Naive "
            f"Bayes of E3; fnb_learned with E3's learnt fuzzy sets), fnb_match, gnb_match, fnb_match_learned "
            f"(the same classifiers trained on passes from matches; with _lanes, weighing the pass's lane too), "
            f"random (passing to a random team-mate), random@NAME (passing when classifier NAME would, to a "
            f"random team-mate), "
            f"chaser (everyone runs at the ball), or FILE.py:Class, a class of yours built as Class(rng) "
            f"(default {default})",
        )
    m.add_argument("--players", type=_type(_players), default=11, help="players a side, 1-11 (default 11)")
    m.add_argument(
        "--half",
        type=_ranged("--half", 0.01, 3600.0, "s"),
        default=300.0,
        help="game time of each of the two halves, 0.01-3600 s (default 300)",
    )
    m.add_argument(
        "--log",
        type=_file("--log"),
        default=None,
        metavar="FILE",
        help="write the game log here (Parquet): every body every step, with the referee's events",
    )
    m.add_argument(
        "--rrd",
        type=_file("--rrd"),
        default=None,
        metavar="FILE",
        help="record the game and every agent's particle cloud here (rerun; open with `rerun FILE`)",
    )
    _live_arg(m)
    m.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    m.add_argument("--json", action="store_true", help="print the summary as JSON")
    m.set_defaults(func=cmd_match)

    sv = sub.add_parser("serve", help="serve a game over TCP to agent processes, viewers and a trainer")
    _game_args(sv)
    sv.add_argument("--host", default="127.0.0.1", help="the address to listen on (default 127.0.0.1, loopback)")
    sv.add_argument("--port", type=_type(_port), default=3100, help="the agents' port (default 3100; 0: any free)")
    sv.add_argument("--monitor-port", type=_type(_port), default=3200, help="viewers' and the trainer's (3200)")
    sv.add_argument(
        "--sync",
        action="store_true",
        help="step a cycle when every agent has answered it with commands ending in (syn), or at the deadline",
    )
    sv.add_argument("--realtime", action="store_true", help="step at wall-clock pace, 0.2 s a cycle")
    sv.add_argument(
        "--deadline",
        type=_ranged("--deadline", 0.001, 60.0, "s"),
        default=1.0,
        help="wall seconds an agent has to answer a cycle, after which its player stands still for it "
        "(0.001-60, default 1)",
    )
    sv.add_argument(
        "--players-per-team",
        type=_type(_players),
        default=11,
        help="the game starts when both "
        "teams have this many agents, 1-11 (default 11), or at the trainer's (kickOff Left)",
    )
    sv.add_argument(
        "--half",
        type=_ranged("--half", 0.01, 3600.0, "s"),
        default=300.0,
        help="game time of each of the two halves, 0.01-3600 s (default 300)",
    )
    sv.add_argument("--log", type=_file("--log"), default=None, metavar="FILE", help="the game log (Parquet)")
    sv.add_argument("--rrd", type=_file("--rrd"), default=None, metavar="FILE", help="the recording (rerun)")
    _live_arg(sv)
    sv.add_argument(
        "--trainer-token",
        default=None,
        metavar="TOKEN",
        help="the token a trainer sends as (auth TOKEN) on the monitor port (default: drawn, printed at start-up)",
    )
    sv.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    sv.add_argument("--json", action="store_true", help="print the summary as JSON")
    sv.set_defaults(func=cmd_serve)

    for name, what in (("agent", "one agent process"), ("team", "a team of agent processes")):
        ag = sub.add_parser(name, help=f"{what} playing the project's own stack on a server")
        ag.add_argument("--team", required=True, help="the team name to join")
        if name == "agent":
            ag.add_argument("--unum", type=_type(_unum), default=0, help="the shirt number, 1-11 (0: the next free)")
        else:
            ag.add_argument("--players", type=_type(_players), default=11, help="agents to start, 1-11 (11)")
        ag.add_argument("--policy", default="fnb", help="POLICY, as for soccer match (default fnb)")
        ag.add_argument("--host", default="127.0.0.1", help="the server's address (default 127.0.0.1)")
        ag.add_argument("--port", type=_type(_port), default=3100, help="the server's agent port (3100)")
        ag.add_argument(
            "--seed", type=_type(_seed), default=0, help="the team's random stream, as soccer match --seed (0)"
        )
        ag.add_argument("--quiet", action="store_true", help="no line at the end")
        ag.set_defaults(func=cmd_agent if name == "agent" else cmd_team)

    t = sub.add_parser(
        "tournament",
        help="a round robin of policies over seeds, resumable, with ratings and their intervals",
        description="Every ordered pair of distinct policies plays every seed (each policy on both sides of "
        "the same seeds); one row per finished match in OUT/results.parquet, then Bradley-Terry ratings, "
        "goal differences and pass completion with 95 %% intervals, on the terminal and in OUT/report.html. "
        "Run again with the same --out to play only the missing matches.",
    )
    _matches_args(
        t, "comma-separated policies (those of soccer match: fnb, gnb, fnb_match, random, chaser, ...) or FILE.py:Class"
    )
    t.add_argument("--out", type=_type(_folder), required=True, metavar="DIR", help="results and report folder")
    t.add_argument("--quiet", action="store_true", help="no progress bar")
    t.add_argument("--json", action="store_true", help="print the result as JSON")
    t.set_defaults(func=cmd_tournament)

    h = sub.add_parser(
        "harvest",
        help="pass episodes from self-play matches: what each passer weighed, whom it chose, how it ended",
    )
    _matches_args(
        h,
        "comma-separated policies that play themselves: random (an exploring, random receiver), fnb, gnb or "
        "FILE.py:Class; only passes a policy records (`PaperTeam.passes`) are harvested",
    )
    h.add_argument("--out", type=_file("--out"), required=True, metavar="FILE", help="the episodes (Parquet)")
    h.add_argument("--json", action="store_true", help="print the summary as JSON")
    h.set_defaults(func=cmd_harvest)

    tr = sub.add_parser(
        "train",
        help="train the pass classifiers on harvested match episodes: fnb_match, gnb_match and fnb_match_learned",
    )
    tr.add_argument("--episodes", required=True, metavar="FILE", help="a harvest's pass episodes (Parquet)")
    tr.add_argument("--models", required=True, metavar="DIR", help="where to write NAME.json (created if missing)")
    tr.add_argument("--seed", type=int, default=0, help="the folds of the learned fuzzy sets (default 0)")
    tr.add_argument(
        "--lanes",
        action="store_true",
        help="weigh the pass's lane too (opponents within 2 m of it, the nearest one's distance), beside the "
        "paper's five attributes: fnb_match_lanes, gnb_match_lanes and fnb_match_learned_lanes",
    )
    tr.add_argument("--json", action="store_true", help="print the summary as JSON")
    tr.set_defaults(func=cmd_train)

    s = sub.add_parser("scenario", help="run a noise-free motion scenario and log it")
    s.add_argument(
        "name",
        choices=("sprint", "kick"),
        help="sprint: an agent runs along +x at full drive; kick: the ball at the centre is kicked along +x",
    )
    _game_args(s)
    s.add_argument(
        "--power",
        type=_ranged("--power", 1.0, 100.0, "%"),
        default=100.0,
        help="kick power, 1-100 percent (default 100)",
    )
    s.add_argument(
        "--elevation",
        type=_ranged("--elevation", 0.0, 50.0, "degrees"),
        default=0.0,
        help="kick elevation, 0-50 degrees (default 0)",
    )
    s.add_argument(
        "--seconds",
        type=_ranged("--seconds", 0.01, 600.0, "s"),
        default=None,
        help="duration, 0.01-600 s (default: sprint 5 s; kick until the ball rests, at most 10 s)",
    )
    s.add_argument("--out", type=_file("--out"), required=True, metavar="FILE", help="trajectory log (Parquet)")
    s.add_argument("--json", action="store_true", help="print the result as JSON")
    s.set_defaults(func=cmd_scenario)

    b = sub.add_parser("bench", help="benchmarks, measured against their peers in the same run")
    b.add_argument(
        "what",
        choices=("world", "localization", "decision", "match", "tournament", "rl", "server"),
        help="world: the event-driven and pure-MuJoCo environments in random play and a scripted match, "
        "raw mj_step and dm_control; localization: one filter "
        "update for 22 agents of 100, 1,000 and 10,000 particles against a loop over the agents; "
        "decision: one receiver choice and training throughput against scikit-learn's GaussianNB; "
        "match: a whole 11 v 11 match of the paper's agents, with and without recording, against "
        "the world alone, and its cycle by layer; tournament: a round robin on one and on W local "
        "processes and on W Ray workers, matches per hour and Ray's cost per task; rl: steps per second of the "
        "single-agent Gymnasium env, alone and as 1, 2 and 4 envs in Gymnasium's sync and async vector envs, "
        "against the raw world; server: percepts and commands written and read per second, and an 11 v 11 "
        "match of 22 agent processes over TCP (--sync) beside the same match in the process, with its "
        "wait per cycle and whether the two logs are the same",
    )
    b.add_argument(
        "--seconds",
        type=_ranged("--seconds", 0.2, 3600.0, "s"),
        default=None,
        help="world: simulated seconds of random play per measurement (default 20); match: game time of "
        "the match, in two halves (default 600); tournament: of each match (default 60); rl: of each "
        "measurement (default 60); server: of the match over TCP (default 60); 0.2-3600",
    )
    b.add_argument("--seed", type=_type(_seed), default=0, help="seed of the game and the random commands")
    b.add_argument(
        "--workers",
        type=_type(lambda t: in_range("--workers", _number(t), 1, 256, integer=True)),
        default=None,
        help="world: also play 2 W random games on W processes against 1 (default 1: not); tournament: "
        "local processes and Ray workers (default 2)",
    )
    b.add_argument("--json", action="store_true", help="print the figures as JSON")
    b.set_defaults(func=cmd_bench)

    f = sub.add_parser("fit", help="refit F_dmax, xi_A, F_kmax, xi_B from trajectory logs")
    f.add_argument("logs", nargs="+", metavar="LOG", help="trajectory logs (Parquet): scenarios or whole matches")
    f.add_argument("--json", action="store_true", help="print the fit as JSON")
    f.set_defaults(func=cmd_fit)

    e = sub.add_parser("experiment", help="the paper's experiments")
    e.add_argument(
        "name",
        choices=("motion", "localization", "passing"),
        help="motion: E1, Table 2 and Figures 3-4; localization: E2, Tables 3-4 and kidnap recovery; "
        "passing: E3, Table 5",
    )
    e.add_argument("--seed", type=_type(_seed), default=0, help="motion, passing: seed of the game (default 0)")
    e.add_argument(
        "--plots",
        type=_type(_folder),
        default=None,
        metavar="DIR",
        help="motion: write Figures 3 and 4 as PNG into this directory (created if missing)",
    )
    e.add_argument(
        "--seeds",
        type=_type(lambda t: in_range("--seeds", _number(t), 1, 1000, integer=True)),
        default=5,
        help="localization: run seeds 0 .. K-1, 1-1000 (default 5)",
    )
    e.add_argument(
        "--rrd",
        type=_file("--rrd"),
        default=None,
        metavar="FILE",
        help="localization: record seed 0's particle clouds to this rerun file",
    )
    e.add_argument(
        "--train",
        type=_type(lambda t: in_range("--train", _number(t), 10, 1_000_000, integer=True)),
        default=1000,
        help="passing: training episodes, 10-1000000 (default 1000)",
    )
    e.add_argument(
        "--test",
        type=_type(lambda t: in_range("--test", _number(t), 1, 1_000_000, integer=True)),
        default=500,
        help="passing: test episodes per strategy, 1-1000000 (default 500)",
    )
    e.add_argument(
        "--marking",
        type=_ranged("--marking", 0.5, 20.0, "m"),
        default=None,
        metavar="M",
        help="passing: a harder test scenario: each opponent within M m of a team-mate drawn at random, instead "
        "of the paper's uniform placement, 0.5-20 m (at 4 m the random receiver succeeds as often as the "
        "paper's: docs/passing.md)",
    )
    _backend_args(e, "episodes (passing) or seeds (localization)")
    e.add_argument(
        "--episodes",
        type=Path,
        default=None,
        metavar="FILE",
        help="passing: train on these saved episodes (Parquet) instead of playing new ones",
    )
    e.add_argument(
        "--save-episodes",
        type=_file("--save-episodes"),
        default=None,
        metavar="FILE",
        help="passing: save the training episodes here (Parquet)",
    )
    e.add_argument(
        "--models",
        type=_type(_folder),
        default=None,
        metavar="DIR",
        help="passing: save the trained models as JSON into this directory",
    )
    e.add_argument("--json", action="store_true", help="print the tables as JSON")
    e.set_defaults(func=cmd_experiment)

    k = sub.add_parser("soak", help="seeded random 11 v 11 play, checked after every cycle")
    k.add_argument(
        "--minutes",
        type=_ranged("--minutes", 0.1, 100000.0, "min"),
        default=10.0,
        help="simulated minutes to play, in games of 10 (default 10)",
    )
    k.add_argument("--seed", type=_type(_seed), default=0, help="seed of the first game (default 0)")
    k.add_argument("--json", action="store_true", help="print the report as JSON")
    k.set_defaults(func=cmd_soak)

    x = sub.add_parser("scene", help="write the assembled MJCF of a game (steps as the world with mj_step)")
    _game_args(x)
    x.add_argument(
        "--left",
        type=_type(lambda t: in_range("--left", _number(t), 0, 11, integer=True)),
        default=11,
        help="players of the left team, 0-11 (default 11)",
    )
    x.add_argument(
        "--right",
        type=_type(lambda t: in_range("--right", _number(t), 0, 11, integer=True)),
        default=11,
        help="players of the right team, 0-11 (default 11)",
    )
    x.add_argument("--out", type=_file("--out"), required=True, metavar="FILE", help="the MJCF file to write")
    x.set_defaults(func=cmd_scene)
    return p


def _traceback(args, e: BaseException) -> None:
    """With --debug or SOCCER3D_DEBUG=1: the traceback of `e` (and of what caused it) on stderr."""
    import os
    import traceback

    if getattr(args, "debug", False) or os.environ.get("SOCCER3D_DEBUG") == "1":
        traceback.print_exception(e, file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    """The command line of `argv` (default: this process's). Run as a program (`argv` None), it first
    restarts itself in the portable mode unless given `--native`; called with `argv`, it computes in
    whatever mode its process runs."""
    as_program = argv is None
    argv = sys.argv[1:] if argv is None else list(argv)
    try:
        if as_program and "--native" not in argv and not portable.started():
            portable.execute([sys.executable, "-m", "soccer", *argv])
    except KeyboardInterrupt:
        print("soccer: interrupted", file=sys.stderr)
        return 130
    for stream in (sys.stdout, sys.stderr):  # a file name that is not UTF-8 prints as the bytes it is
        if hasattr(stream, "reconfigure"):
            stream.reconfigure(errors="surrogateescape")
    args = parser().parse_args(argv)
    import os

    if args.debug:
        os.environ["SOCCER3D_DEBUG"] = "1"
    elif os.environ.get("SOCCER3D_DEBUG") != "1":
        # rerun's own log lines (its write errors among them) would repeat, unformatted, what a recording's
        # close() checks and reports in one line; --debug keeps them
        os.environ.setdefault("RUST_LOG", "off")
    try:
        with stop_once():
            return args.func(args)
    except ValueError as e:
        _traceback(args, e)
        print(f"soccer {args.command}: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        _traceback(args, e)
        text = f"{e.filename}: {e.strerror}" if e.filename and e.strerror else str(e)
        print(f"soccer {args.command}: error: {text}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as e:
        print(f"soccer {args.command}: {str(e) or 'interrupted'}", file=sys.stderr)
        return 143 if isinstance(e, Terminated) else 130


if __name__ == "__main__":
    sys.exit(main())
