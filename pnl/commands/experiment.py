"""``pnlc experiment FILE --out DIR [--seed S | --seeds 1-20] [--workers [N]]
[--scheduler tcp://HOST:PORT] [--no-progress] [--html]``: run a declared experiment (TOML).

Prints the result table, writes ``DIR/NAME.json``, ``DIR/NAME.csv`` (one row per run),
``DIR/NAME_stats.csv`` (mean, SD, 95 % interval per grid point) and the chart
``DIR/NAME.png`` / ``DIR/NAME.svg``.  Every finished run is kept under ``DIR/runs/``:
the same command again runs only the missing ones.  Without ``--workers`` the runs go
in this process; ``--workers N`` starts a Dask ``LocalCluster`` of N processes
(``--workers`` alone: one per core), ``--scheduler`` uses an existing Dask cluster.
``--html`` writes a page per run that plays it (``DIR/html/``, see
:mod:`pnl.runtime.robot.pages`).

Exit 0 when every run completed without collision, 1 when some run did not complete
or collided, 2 for a bad experiment file or options, or runs that failed, 130 when
interrupted (the finished runs are kept).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import pnl
from pnl.exitcodes import Exit
from pnl.runtime.robot.facade import (
    ExperimentError,
    format_table,
    load_experiment,
    parse_seeds,
    run_experiment,
    write_outputs,
)


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser("experiment", help="run a declared experiment (TOML): sweep, CSV, chart")
    p.add_argument("file", help="the experiment file, e.g. models/dual_arm/fig8.toml")
    p.add_argument("--out", required=True, help="directory for the results and stored runs")
    seeds = p.add_mutually_exclusive_group()
    seeds.add_argument("--seed", type=int, help="one seed (fresh component lists)")
    seeds.add_argument("--seeds", help="seeds to run, e.g. 1-20 or 1,3,5-7")
    p.add_argument(
        "--workers",
        type=int,
        nargs="?",
        const=-1,  # --workers alone: one per core
        default=1,
        help="run on a Dask LocalCluster of N processes (alone: one per core; 1: in process)",
    )
    p.add_argument("--scheduler", help="run on an existing Dask cluster, tcp://HOST:PORT")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--html",
        action="store_true",
        help="write a web page per run (the runs the file's [html] table selects) "
        "to DIR/html/, with an index (docs/animate.md)",
    )
    p.set_defaults(func=run)


def _error(text: str) -> int:
    sys.stderr.write(f"pnlc experiment: error: {text}\n")
    return Exit.ERROR


def run(args: argparse.Namespace) -> int:
    from pnl.runtime.robot.progress import sweep_progress
    from pnl.runtime.robot.sweep import RunStore, default_workers

    if args.seed is not None and args.seed < 0:
        return _error("--seed must be >= 0")
    seeds = None
    if args.seeds is not None:
        try:
            seeds = parse_seeds(args.seeds)
        except ValueError as err:
            return _error(f"--seeds: {err}")
    if args.workers == 0 or args.workers < -1:
        return _error("--workers must be >= 1")
    workers = default_workers() if args.workers == -1 else args.workers
    if args.scheduler is not None and args.workers != 1:
        return _error("give --workers or --scheduler, not both")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        return _error(f"{out} exists and is not a directory")
    update, stop = sweep_progress(not args.no_progress)
    try:
        exp = load_experiment(args.file, pnl.load)
        result = run_experiment(
            exp, args.seed, out, update, seeds=seeds, workers=workers, scheduler=args.scheduler
        )
    except ExperimentError as err:
        stop()
        return _error(str(err))
    except KeyboardInterrupt:
        stop()
        stored = len(RunStore(out))
        sys.stderr.write(
            f"pnlc experiment: interrupted; {stored} finished runs are kept in {out / 'runs'}, "
            "the same command resumes\n"
        )
        return Exit.INTERRUPTED
    stop()
    print(format_table(result))
    print(f"{result.ran} runs ran ({result.workers}), {result.reused} found in {out / 'runs'}")
    for failure in result.failures:
        sys.stderr.write(f"pnlc experiment: run failed: {failure}\n")
    for path in write_outputs(result, out):
        print(f"wrote {path}")
    if args.html:
        from pnl.commands.robot_page import sweep_page
        from pnl.runtime.robot.pages import PageError, write_pages

        try:
            pages = write_pages(result, out, sweep_page)
        except PageError as err:
            return _error(f"--html: {err}")
        except OSError as err:
            return _error(f"--html: cannot write the pages: {err.strerror}")
        print(f"wrote {len(pages) - 1} pages and {pages[-1]}")
    if result.failures:
        return Exit.ERROR
    return Exit.OK if result.succeeded else Exit.VIOLATED
