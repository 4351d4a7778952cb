"""``pnlc experiment FILE --out DIR [--seed S]``: run a declared experiment (TOML).

Prints the result table, writes ``DIR/NAME.json`` and the chart ``DIR/NAME.png`` /
``DIR/NAME.svg``.  Exit 0 when every run completed without collision, 1 when
some run did not complete or collided, 2 for a bad experiment file.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pnl.experiment import (
    ExperimentError,
    format_table,
    load_experiment,
    main_progress,
    run_experiment,
    write_outputs,
)


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("experiment", help="run a declared experiment (TOML): sweep, JSON, chart")
    p.add_argument("file", help="the experiment file, e.g. models/dual_arm/fig8.toml")
    p.add_argument("--out", required=True, help="directory for NAME.json, NAME.png, NAME.svg")
    p.add_argument("--seed", type=int, help="generate the component lists with this seed")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    if args.seed is not None and args.seed < 0:
        sys.stderr.write("pnlc experiment: error: --seed must be >= 0\n")
        return 2
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        sys.stderr.write(f"pnlc experiment: error: {out} exists and is not a directory\n")
        return 2
    update, stop = main_progress(not args.no_progress)
    try:
        exp = load_experiment(args.file)
        result = run_experiment(exp, args.seed, out, update)
    except ExperimentError as err:
        stop()
        sys.stderr.write(f"pnlc experiment: error: {err}\n")
        return 2
    stop()
    print(format_table(result))
    for path in write_outputs(result, out):
        print(f"wrote {path}")
    bad = [r for r in result.rows if not r["completed"] or r["collisions"]]
    return 1 if bad else 0
