"""Command line: ``python -m pytwinworm report OUTDIR [--targets K] [--repeats M] [--seed S]
[--sweep-targets K] [--sweep-repeats M] [--sweep-seeds N] [--sweep-steps N]``."""

from __future__ import annotations

import argparse
import sys
from typing import List, Optional

from . import __version__


def main(argv: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pytwinworm",
                                     description="twinworm from Python")
    parser.add_argument("--version", action="version", version=__version__)
    sub = parser.add_subparsers(dest="command", required=True)
    rep = sub.add_parser("report", help="write the figures (PNG) and a markdown page")
    rep.add_argument("outdir", help="output directory (created if needed)")
    rep.add_argument("--targets", type=int, default=10, help="targets per class (K)")
    rep.add_argument("--repeats", type=int, default=10, help="moves per target (M)")
    rep.add_argument("--seed", type=int, default=1)
    rep.add_argument("--sweep-targets", type=int, default=4,
                     help="targets per class of each sweep point (default 4)")
    rep.add_argument("--sweep-repeats", type=int, default=4,
                     help="moves per target of each sweep point (default 4)")
    rep.add_argument("--sweep-seeds", type=int, default=3, help="sweep seeds per value")
    rep.add_argument("--sweep-steps", type=int, default=5,
                     help="sweep values per non-pole axis (the pole axes run 11)")
    rep.add_argument("--quiet", action="store_true", help="no progress bar")
    args = parser.parse_args(argv)
    if args.command == "report":
        import matplotlib

        matplotlib.use("Agg")
        from .report import write_report

        try:
            paths = write_report(args.outdir, targets_per_class=args.targets,
                                 repeats=args.repeats, seed=args.seed,
                                 progress=not args.quiet,
                                 sweep={"targets_per_class": args.sweep_targets,
                                        "repeats": args.sweep_repeats,
                                        "seeds": args.sweep_seeds,
                                        "steps": args.sweep_steps})
        except ValueError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        for p in paths:
            print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
