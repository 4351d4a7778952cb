"""Benchmark: the explorer on nets it cannot pack by P-invariants, against Kanban-4.

    python bench/bench_unpacked.py                 # the default seeds (about a minute)
    python bench/bench_unpacked.py --seeds 5 8 13  # other random nets
    python bench/bench_unpacked.py --max-states 150000

Unbounded random nets (6 places, 5 transitions, weights 1-2 on input arcs and 1-2 on output
arcs; :func:`random_net`) are explored with :func:`pnl.compiler.analysis.statespace.explore` up to
``--max-states`` markings, as ``pnlc verify`` does once it has proved them unbounded; the
peer is Kanban N=4 of the MCC corpus (454,475 markings, every place bounded by
P-invariants: the packed path), explored whole.  Every measurement runs in a fresh
subprocess and counts the CPU time of the exploration (P-invariants included, as in
``bench_verify.py``).  The table gives markings per CPU second, the BFS depth (a depth near
the number of markings means thin layers) and the ratio to Kanban-4's rate; the goal is a
ratio of at least 1/3 on every net.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import random
import subprocess
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from corpus_files import corpus_dir  # noqa: E402

CORPUS = corpus_dir()  # tests/corpus/, or $PNL_CORPUS
SEEDS = [5, 8, 12, 13, 18, 24, 26]  # the unbounded ones among seeds 1-30; 5 has thin layers


def random_net(seed: int, n_places: int = 6, n_transitions: int = 5) -> Any:
    from pnl.build import NetBuilder

    rng = random.Random(seed)
    b = NetBuilder(f"u{seed}")
    for p in range(n_places):
        b.place(f"p{p}", rng.choice([0, 1, 1, 2]))
    for t in range(n_transitions):
        k = rng.randint(1, 2)
        pre = {f"p{p}": rng.randint(1, 2) for p in rng.sample(range(n_places), k)}
        k = rng.randint(1, 3)
        post = {f"p{p}": rng.randint(1, 2) for p in rng.sample(range(n_places), k)}
        b.transition(f"t{t}", pre=pre, post=post)
    return b.build()


def kanban(n: int) -> Any:
    from pnl.compiler.formats.pnml_read import load_pnml

    net = load_pnml(str(CORPUS / "mcc" / "Kanban-PT-00005" / "model.pnml"))
    places = tuple(dataclasses.replace(p, initial=n if p.initial else 0) for p in net.places)
    return dataclasses.replace(net, name=f"kanban-{n}", places=places)


def child(spec: str, max_states: int) -> None:
    import time

    from pnl.compiler.analysis.invariants import invariants
    from pnl.compiler.analysis.statespace import Budget, compile_net, explore

    net = kanban(4) if spec == "kanban-4" else random_net(int(spec))
    t0 = time.process_time()
    sb = invariants(net, timeout=2.0).structural_bounds(net)
    cn = compile_net(net, bounds=[sb.get(p) for p in range(len(net.places))])
    budget = Budget(max_states=None if spec == "kanban-4" else max_states, keep_edges=False)
    ss = explore(cn, budget)
    dt = time.process_time() - t0
    bounded = sum(1 for p in range(len(net.places)) if p in sb)
    out = {"states": ss.n_states, "depth": ss.depth, "cpu": dt, "bounded": bounded}
    print(json.dumps(out))


def run(spec: str, max_states: int) -> dict[str, float] | None:
    cp = subprocess.run(
        [sys.executable, __file__, "--child", spec, "--max-states", str(max_states)],
        capture_output=True,
        text=True,
        timeout=1800,
    )
    lines = [ln for ln in cp.stdout.splitlines() if ln.startswith("{")]
    if cp.returncode != 0 or not lines:
        sys.stderr.write(cp.stderr[-2000:])
        return None
    result: dict[str, float] = json.loads(lines[-1])
    return result


def main() -> None:
    ap = argparse.ArgumentParser(allow_abbrev=False)
    ap.add_argument("--child")
    ap.add_argument("--seeds", type=int, nargs="*", default=SEEDS)
    ap.add_argument("--max-states", type=int, default=150_000)
    args = ap.parse_args()
    if args.child:
        child(args.child, args.max_states)
        return
    peer = run("kanban-4", args.max_states)
    if peer is None:
        sys.exit("kanban-4 failed")
    peer_rate = peer["states"] / peer["cpu"]
    print(
        f"{'net':<12}{'bounded':>8}{'states':>10}{'depth':>8}{'CPU s':>8}{'st/s':>10}{'ratio':>8}"
    )
    print(
        f"{'kanban-4':<12}{int(peer['bounded']):>8}{int(peer['states']):>10,}"
        f"{int(peer['depth']):>8}{peer['cpu']:>8.2f}{peer_rate:>10,.0f}{1.0:>8.2f}"
    )
    worst = None
    for seed in args.seeds:
        a = run(str(seed), args.max_states)
        if a is None:
            print(f"seed {seed:<7} failed")
            continue
        rate = a["states"] / a["cpu"]
        worst = rate / peer_rate if worst is None else min(worst, rate / peer_rate)
        print(
            f"{'seed ' + str(seed):<12}{int(a['bounded']):>8}{int(a['states']):>10,}"
            f"{int(a['depth']):>8}{a['cpu']:>8.2f}{rate:>10,.0f}{rate / peer_rate:>8.2f}",
            flush=True,
        )
    if worst is not None:
        print(f"worst ratio {worst:.2f} (goal: at least 0.33)")


if __name__ == "__main__":
    main()
