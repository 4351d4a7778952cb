"""Benchmark: state-space exploration, pnlc vs pm4py, side by side in one run.

    python bench/bench_verify.py            # default set (a couple of minutes)
    python bench/bench_verify.py --large    # also Kanban-5 (2.5 M states) and the MCC large tier
    python bench/bench_verify.py --pm4py-max 20000   # run pm4py only up to this many states

Every measurement runs in a fresh subprocess, which reports its wall time for the exploration
and its peak resident memory above the baseline after imports (``ru_maxrss``).  pnlc explores
with :func:`pnl.compiler.analysis.statespace.explore` (edges not stored, as pm4py's graph is not
needed
for the count); pm4py with ``construct_reachability_graph``.  Nets: dining philosophers
(left fork then right fork, N = 5..12), the Kanban model of the MCC corpus with the pool
places set to N, FMS-2 and SharedMemory-5/10 from the corpus.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from builders import philosophers_left_right as philosophers  # noqa: E402
from builders import pm4py_net  # noqa: E402
from corpus_files import corpus_dir  # noqa: E402

CORPUS = corpus_dir()  # tests/corpus/, or $PNL_CORPUS


def corpus_net(spec: str):  # type: ignore[no-untyped-def]
    from pnl.compiler.formats.pnml_read import load_pnml

    if spec.startswith("kanban-"):
        n = int(spec.split("-")[1])
        net = load_pnml(str(CORPUS / "mcc" / "Kanban-PT-00005" / "model.pnml"))
        places = tuple(dataclasses.replace(p, initial=n if p.initial else 0) for p in net.places)
        return dataclasses.replace(net, name=spec, places=places)
    return load_pnml(str(CORPUS / "mcc" / spec / "model.pnml"))


def make(spec: str):  # type: ignore[no-untyped-def]
    if spec.startswith("philosophers-"):
        return philosophers(int(spec.split("-")[1]))
    return corpus_net(spec)


def _rss_mb() -> float:
    import resource

    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def child(tool: str, spec: str) -> None:
    import time

    net = make(spec)
    if tool == "pnlc":
        from pnl.compiler.analysis.invariants import invariants
        from pnl.compiler.analysis.statespace import Budget, compile_net, explore

        base = _rss_mb()
        t0 = time.perf_counter()
        sb = invariants(net, timeout=2.0).structural_bounds(net)  # as pnlc verify does
        cn = compile_net(net, bounds=[sb.get(p) for p in range(len(net.places))])
        ss = explore(cn, Budget(keep_edges=False))
        dt = time.perf_counter() - t0
        out = {
            "states": ss.n_states,
            "edges": ss.n_edges,
            "seconds": dt,
            "bytes_per_state": ss.bytes_per_state(),
        }
    else:
        import io
        from contextlib import redirect_stdout

        with redirect_stdout(io.StringIO()):
            from pm4py.objects.petri_net.utils.reachability_graph import (
                construct_reachability_graph,
            )

            pn, m0 = pm4py_net(net)
        base = _rss_mb()
        t0 = time.perf_counter()
        ts = construct_reachability_graph(pn, m0)
        dt = time.perf_counter() - t0
        out = {"states": len(ts.states), "edges": len(ts.transitions), "seconds": dt}
    out["peak_mb"] = max(0.0, _rss_mb() - base)
    print(json.dumps(out))


def run(tool: str, spec: str, timeout: float) -> dict[str, float] | None:
    try:
        cp = subprocess.run(
            [sys.executable, __file__, "--child", tool, spec],
            capture_output=True,
            text=True,
            timeout=timeout,
            env={**os.environ},
        )
    except subprocess.TimeoutExpired:
        return None
    lines = [ln for ln in cp.stdout.splitlines() if ln.startswith("{")]
    if cp.returncode != 0 or not lines:
        sys.stderr.write(cp.stderr[-2000:])
        return None
    result: dict[str, float] = json.loads(lines[-1])
    return result


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--child", nargs=2, metavar=("TOOL", "NET"))
    ap.add_argument("--large", action="store_true")
    ap.add_argument(
        "--pm4py-max",
        type=int,
        default=15000,
        help="run pm4py only on nets with at most this many states",
    )
    ap.add_argument("--pm4py-timeout", type=float, default=60.0)
    args = ap.parse_args()
    if args.child:
        child(*args.child)
        return
    nets = [f"philosophers-{n}" for n in range(5, 13)]
    nets += ["FMS-PT-00002", "SharedMemory-PT-000005", "kanban-3", "kanban-4"]
    if args.large:
        nets += ["kanban-5", "SharedMemory-PT-000010", "Railroad-PT-010"]
    print(
        f"{'net':<24}{'states':>10}{'pnlc st/s':>12}{'pnlc MB':>9}{'B/state':>9}"
        f"{'pm4py st/s':>12}{'pm4py MB':>10}{'ratio':>8}"
    )
    for spec in nets:
        a = run("pnlc", spec, 600)
        if a is None:
            print(f"{spec:<24} pnlc failed")
            continue
        rate = a["states"] / a["seconds"]
        b = None
        if a["states"] <= args.pm4py_max:
            b = run("pm4py", spec, args.pm4py_timeout)
        if b is not None:
            assert b["states"] == a["states"], (spec, a, b)
            prate = b["states"] / b["seconds"]
            peer = f"{prate:>12,.0f}{b['peak_mb']:>10.1f}{rate / prate:>7.0f}x"
        else:
            peer = f"{'(skipped)':>12}{'':>10}{'':>8}"
        print(
            f"{spec:<24}{int(a['states']):>10,}{rate:>12,.0f}{a['peak_mb']:>9.1f}"
            f"{a['bytes_per_state']:>9.1f}{peer}",
            flush=True,
        )


if __name__ == "__main__":
    main()
