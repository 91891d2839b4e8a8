"""Command line: ``msmpy <command> --help``."""

from __future__ import annotations

import argparse
import sys


def _demo(args: argparse.Namespace) -> int:
    from . import demo

    demo.run(args.out, duration=args.duration, nodes=args.nodes, quiet=args.quiet)
    return 0


def _info(args: argparse.Namespace) -> int:
    from . import _core, __version__

    print(f"msmpy {__version__}; {_core.build_info()}")
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="msmpy", description="Shape servoing of soft objects with a mass-spring model.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("demo", help="run the simulated demonstration, print a summary, write a plot",
                       description="Deforms the thesis's sparse block with three tools and checks the model's "
                                   "one-period prediction A u + b every period (writes summary.json, log.csv, demo.png).")
    p.add_argument("--out", default="out/demo", help="output folder (default: out/demo)")
    p.add_argument("--duration", type=float, default=2.0, help="simulated time in s (default: 2)")
    p.add_argument("--nodes", type=int, default=1542, help="approximate node count of the block (default: 1542)")
    p.add_argument("--quiet", action="store_true", help="print nothing")
    p.set_defaults(func=_demo)
    p = sub.add_parser("info", help="print the version and the compiled components")
    p.set_defaults(func=_info)
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, RuntimeError) as e:
        print(f"msmpy {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
