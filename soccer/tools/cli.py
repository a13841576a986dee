"""`soccer <command>`: matches, scenarios, benchmarks and the scene's MJCF."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

from ..protocol.field import Field
from ..sim.config import GameConfig, parse_field


def _game_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--seed", type=int, default=0, help="seed of every random draw (default 0)")
    p.add_argument("--field", type=parse_field, default=None, metavar="LxW",
                   help="fix the field size, e.g. 105x68 (default: drawn from the seed)")
    p.add_argument("--ball-mass", type=float, default=None, help="fix the ball mass in kg (default: drawn)")
    p.add_argument("--goal-height", type=float, default=2.0, help="goal height in m (the paper's 2.0; the 2006 server's 1.6)")


def _config(args) -> GameConfig:
    return GameConfig.draw(args.seed, field_size=args.field, ball_mass=args.ball_mass,
                           field=Field(goal_height=args.goal_height))


def _out_path(text: str) -> Path:
    path = Path(text)
    if path.is_dir():
        raise argparse.ArgumentTypeError(f"--out must name a file, got the directory {text}")
    if not path.parent.exists():
        raise argparse.ArgumentTypeError(f"the directory of --out does not exist: {path.parent}")
    return path


def _print(result: dict, as_json: bool) -> None:
    if as_json:
        print(json.dumps(result, indent=2))
    else:
        for k, v in result.items():
            print(f"{k}: {v}")


def cmd_match(args) -> int:
    from .match import match_config, run_match

    cfg = match_config(args.seconds, _config(args))
    result = run_match(cfg, args.out, progress=not args.quiet)
    _print(result, args.json)
    return 0 if result["complete"] else 130


def cmd_scenario(args) -> int:
    from . import scenarios

    cfg = _config(args)
    if args.name == "sprint":
        path = scenarios.sprint(args.out, cfg, seconds=args.seconds or 5.0)
    else:
        path = scenarios.kick(args.out, cfg, power=args.power, elevation_deg=args.elevation,
                              seconds=args.seconds or 10.0)
    _print({"scenario": args.name, "log": str(path), "seed": args.seed}, args.json)
    return 0


def cmd_bench(args) -> int:
    from .bench import bench_world

    _print(bench_world(seconds=args.seconds, seed=args.seed), args.json)
    return 0


def cmd_fit(args) -> int:
    from .fit import fit_logs

    result = fit_logs(args.logs)
    if args.json:
        print(json.dumps(result, indent=2))
        return 0
    for name in ("F_dmax", "xi_A", "F_kmax", "xi_B"):
        v, se, paper = result[name], result[name + "_se"], result["paper"][name]
        text = "not fitted" if v is None else f"{v:.6g} +- {se:.2g}   (paper {paper:g}, {100 * (v / paper - 1):+.3f} %)"
        print(f"{name:7s} {text}")
    print("segments:", result["segments"])
    for note in result["notes"]:
        print("note:", note)
    return 0


def cmd_experiment(args) -> int:
    from .experiments import motion_experiment, write_figures

    result = motion_experiment(seed=args.seed)
    table = dict(result.table)
    if args.plots is not None:
        table["figures"] = [str(p) for p in write_figures(result, args.plots)]
    if args.json:
        print(json.dumps(table, indent=2))
        return 0
    print(f"Table 2 (seed {args.seed}): absolute position error of the models against the noise-free world, m")
    print(f"{'model':16s} {'mean':>10s} {'std':>10s} {'paper mean':>11s} {'paper std':>10s}")
    for key in ("agent", "ball_xy", "ball_z", "ball_z_bounce"):
        row = table[key]
        paper = (f"{row['paper_mean']:11.6f} {row['paper_std']:10.6f}" if "paper_mean" in row else f"{'-':>11s} {'-':>10s}")
        print(f"{key:16s} {row['mean']:10.6f} {row['std']:10.6f} {paper}")
    print("goto:", table["goto"])
    print("dribble:", table["dribble"])
    for f in table.get("figures", []):
        print("figure:", f)
    return 0


def cmd_scene(args) -> int:
    from ..sim.roster import Roster
    from ..sim.scene import scene_xml

    text = scene_xml(_config(args), Roster.full(args.left, args.right))
    tmp = args.out.with_name(f".{args.out.name}.partial")
    tmp.write_text(text)
    os.replace(tmp, args.out)
    print(args.out)
    return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="soccer", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)

    m = sub.add_parser("match", help="play a headless match and log its trajectories")
    _game_args(m)
    m.add_argument("--seconds", type=float, default=60.0, help="game time to play (default 60)")
    m.add_argument("--out", type=_out_path, default=None, help="trajectory log (Parquet)")
    m.add_argument("--quiet", action="store_true", help="no progress lines")
    m.add_argument("--json", action="store_true")
    m.set_defaults(func=cmd_match)

    s = sub.add_parser("scenario", help="run a noise-free motion scenario and log it")
    s.add_argument("name", choices=("sprint", "kick"))
    _game_args(s)
    s.add_argument("--power", type=float, default=100.0, help="kick power, percent (default 100)")
    s.add_argument("--elevation", type=float, default=0.0, help="kick elevation, degrees (default 0)")
    s.add_argument("--seconds", type=float, default=None, help="duration (sprint 5 s, kick: at most 10 s)")
    s.add_argument("--out", type=_out_path, required=True, help="trajectory log (Parquet)")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=cmd_scenario)

    b = sub.add_parser("bench", help="benchmarks")
    b.add_argument("what", choices=("world",))
    b.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per measurement")
    b.add_argument("--seed", type=int, default=0)
    b.add_argument("--json", action="store_true")
    b.set_defaults(func=cmd_bench)

    f = sub.add_parser("fit", help="refit F_dmax, xi_A, F_kmax, xi_B from trajectory logs")
    f.add_argument("logs", nargs="+", help="trajectory logs (Parquet)")
    f.add_argument("--json", action="store_true")
    f.set_defaults(func=cmd_fit)

    e = sub.add_parser("experiment", help="the paper's experiments")
    e.add_argument("name", choices=("motion",))
    e.add_argument("--seed", type=int, default=0)
    e.add_argument("--plots", type=Path, default=None, metavar="DIR", help="write Figures 3 and 4 as PNG here")
    e.add_argument("--json", action="store_true")
    e.set_defaults(func=cmd_experiment)

    x = sub.add_parser("scene", help="write the assembled MJCF of a game")
    _game_args(x)
    x.add_argument("--left", type=int, default=11)
    x.add_argument("--right", type=int, default=11)
    x.add_argument("--out", type=_out_path, required=True)
    x.set_defaults(func=cmd_scene)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except ValueError as e:
        print(f"soccer {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
