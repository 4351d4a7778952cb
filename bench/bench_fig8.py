"""Benchmark: the wall time of the full Fig. 8 sweep in Python, and where it goes.

Runs ``models/dual_arm/fig8.toml`` (3 lists x (Robot 1, Robot 2, Robot 3 at SD 0..7)
= 30 runs) through the declared-experiment runner, then prints per robot the
firings, simulated time units and their rates (CPU time of this process, so that
a busy shared machine does not distort the ratios); side by side in the same run, the
same runs (a) with the position trace written to JSON Lines and (b) with the host
guards answered through a counting wrapper, to show what the host costs.

    python bench/bench_fig8.py            # the full sweep (about 15 s on a quiet core)
    python bench/bench_fig8.py --quick    # the list of 100 only
"""

from __future__ import annotations

import argparse
import io
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import pnl  # noqa: E402
from pnl.runtime.robot.components import read_csv  # noqa: E402
from pnl.runtime.robot.facade import load_experiment, run_experiment  # noqa: E402
from pnl.runtime.robot.host import RobotHost  # noqa: E402
from pnl.runtime.robot.run import run_robot  # noqa: E402

FIG8 = ROOT / "models" / "dual_arm" / "fig8.toml"


def sweep_wall() -> tuple[float, float, int]:
    t0, c0 = time.perf_counter(), time.process_time()
    result = run_experiment(load_experiment(FIG8, pnl.load))
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    return wall, cpu, sum(r["firings"] for r in result.rows)


def per_robot(counts: list[int]) -> None:
    exp = load_experiment(FIG8, pnl.load)
    nets = {r.name: pnl.load(str(r.model)) for r in exp.robots}
    calls: dict[str, int] = defaultdict(int)
    original = RobotHost.guard

    def counting(self, call, transition):  # type: ignore[no-untyped-def]
        calls[call.name] += 1
        return original(self, call, transition)

    print(
        f"{'robot':<26}{'list':>6}{'firings':>10}{'sim time':>10}{'cpu s':>9}"
        f"{'firings/s':>12}{'+trace s':>10}{'ratio':>7}{'guards':>10}"
    )
    for n in counts:
        comps = read_csv(FIG8.parent / f"components_{n}.csv")
        for r in exp.robots:
            for sd in r.safety_distances:
                t0 = time.process_time()
                res = run_robot(nets[r.name], comps, sd=sd)
                wall = time.process_time() - t0
                t0 = time.process_time()
                run_robot(nets[r.name], comps, sd=sd, trace=io.StringIO())
                traced = time.process_time() - t0
                calls.clear()
                RobotHost.guard = counting  # type: ignore[method-assign]
                try:
                    run_robot(nets[r.name], comps, sd=sd)
                finally:
                    RobotHost.guard = original  # type: ignore[method-assign]
                label = r.name if sd is None else f"{r.name} SD {sd}"
                print(
                    f"{label:<26}{n:>6}{res.firings:>10}{res.end_time:>10}{wall:>9.3f}"
                    f"{res.firings / wall:>12,.0f}{traced:>10.3f}{traced / wall:>7.2f}"
                    f"{sum(calls.values()):>10}"
                )


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="the list of 100 only, no full sweep")
    args = ap.parse_args()
    if not args.quick:
        wall, cpu, firings = sweep_wall()
        print(
            f"full Fig. 8 sweep (30 runs): {wall:.1f} s wall, {cpu:.1f} s CPU, "
            f"{firings:,} firings, {firings / cpu:,.0f} firings per CPU second"
        )
    per_robot([100] if args.quick else [100, 200, 300])


if __name__ == "__main__":
    main()
