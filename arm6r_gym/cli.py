"""The ``arm6r`` command line: thin subcommands over library functions.

Every subcommand is a function ``cmd_<name>(args) -> int`` that tests can call directly;
``main(argv)`` parses and dispatches.
"""

from __future__ import annotations

import argparse
import sys

from arm6r_gym import __version__

__all__ = ["build_parser", "main"]


def cmd_bench(args: argparse.Namespace) -> int:
    from arm6r_gym import bench

    sections = ["kinematics", "env"] if args.only == "all" else [args.only]
    for section in sections:
        if section == "kinematics":
            rows = bench.bench_kinematics(n_batch=args.n)
            print(bench.format_table(rows, "Kinematics and planning"))
        elif section == "env":
            print(bench.format_table(bench.bench_env(quick=args.quick), "Simulator and environments"))
        print()
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="arm6r", description="arm6r-gym: the 6R arm of SPEC.md as Gymnasium environments.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    parser.add_argument("--version", action="version", version=f"arm6r-gym {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("bench", help="print the benchmark tables (ratios against same-run references)",
                       formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    p.add_argument("--only", choices=["all", "kinematics", "env"], default="kinematics",
                   help="which table to print")
    p.add_argument("--n", type=int, default=100_000, help="batch size for the batched IK/FK figures")
    p.add_argument("--quick", action="store_true", help="shorter environment runs (noisier figures)")
    p.set_defaults(func=cmd_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    return int(args.func(args) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
