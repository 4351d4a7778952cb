"""Benchmark: a seeded Fig. 8 sweep in this process against Dask.

Runs ``models/dual_arm/fig8.toml`` over seeds 1-20 (30 runs a seed, 600 in all) three
times, without a store (every run executes):

* in this process (``workers=1``, no Dask): the reference;
* on a Dask ``LocalCluster`` of 1 worker process: the per-run overhead of the Dask path
  (serialising the run, scheduling, the result back), ``(dask1 - in-process) / runs``;
* on a ``LocalCluster`` of 2 worker processes: the speed-up over in-process.

The clusters are started before the clock starts (their start-up is printed apart), and
the three tables are compared (they must be identical).  The load average is printed
before and after: on a shared machine the speed-up can only be as good as the free cores.

    python bench/bench_sweep.py                 # seeds 1-20, 600 runs (minutes)
    python bench/bench_sweep.py --seeds 1-4     # fewer runs
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import pnl  # noqa: E402
from pnl.runtime.robot.facade import load_experiment, parse_seeds, run_experiment, to_csv  # noqa: E402

FIG8 = ROOT / "models" / "dual_arm" / "fig8.toml"


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def timed(label: str, **kw: object) -> tuple[float, float, str, int]:
    exp = load_experiment(FIG8, pnl.load)
    t0, c0 = time.perf_counter(), time.process_time()
    result = run_experiment(exp, **kw)  # type: ignore[arg-type]
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f"{label:<28}{wall:>9.1f} s wall {cpu:>8.1f} s CPU here   load {load()}", flush=True)
    assert not result.failures, result.failures
    return wall, cpu, to_csv(result), len(result.rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", default="1-20", help="seeds (default 1-20: 600 runs)")
    args = ap.parse_args()
    seeds = parse_seeds(args.seeds)
    from dask.distributed import LocalCluster

    print(f"Fig. 8 over seeds {args.seeds} on {os.cpu_count()} cores, load {load()}")
    base, _, table, runs = timed("in process", seeds=seeds)
    t0 = time.perf_counter()
    with LocalCluster(n_workers=1, threads_per_worker=1, dashboard_address="127.0.0.1:0") as one:
        print(f"LocalCluster(1) start-up {time.perf_counter() - t0:.1f} s")
        dask1, _, t1, _ = timed("Dask, 1 worker", seeds=seeds, scheduler=one.scheduler_address)
    t0 = time.perf_counter()
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address="127.0.0.1:0") as two:
        print(f"LocalCluster(2) start-up {time.perf_counter() - t0:.1f} s")
        dask2, _, t2, _ = timed("Dask, 2 workers", seeds=seeds, scheduler=two.scheduler_address)
    assert t1 == table and t2 == table, "the tables differ"
    over = (dask1 - base) / runs
    print(f"{runs} runs; tables identical")
    print(
        f"per-run overhead of the Dask path: {over * 1000:+.1f} ms a run "
        f"({(dask1 / base - 1) * 100:+.1f} % of in-process; goal < 5 %)"
    )
    print(f"speed-up of 2 workers over in-process: {base / dask2:.2f}x (goal >= 1.8x)")


if __name__ == "__main__":
    main()
