"""Benchmark: structural reductions (pnl.compiler.analysis.reduce) before the deadlock exploration.

    python bench/bench_reduction_structural.py                    # every MCC corpus model
    python bench/bench_reduction_structural.py --max-states 500000 --timeout 60
    python bench/bench_reduction_structural.py Philosophers-PT-000010 Kanban-PT-00005
    python bench/bench_reduction_structural.py --queries    # per query: reduce_for_query

With ``--queries``: for each model, the ReachabilityCardinality, ReachabilityFireability and
CTLCardinality formulas through :func:`pnl.compiler.analysis.reduce.reduce_for_query`: how many got
each preserved class and the mean places and transitions left (no exploration).

For each model of ``tests/corpus/mcc`` (or the ones named): places and transitions before and
after ``reduce(net, preserve="deadlock")``, the rules applied, the seconds the reduction took,
and for the original and the reduced net the markings stored by
:func:`pnl.compiler.analysis.statespace.explore` (edges not kept) and its seconds, each within the
budget (``-`` past it), and the deadlock verdict of the reduced net against the published
one (``ok``/``WRONG``; a lifted witness is replayed on the original).
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from corpus_files import corpus_dir  # noqa: E402

from pnl.compiler.analysis.reduce import reduce  # noqa: E402
from pnl.compiler.analysis.statespace import Budget, StateSpace, compile_net, explore  # noqa: E402
from pnl.compiler.formats.pnml_read import load_pnml  # noqa: E402
from pnl.firing import enabled_transitions, replay  # noqa: E402
from pnl.ir import Net  # noqa: E402

CORPUS = corpus_dir()


def run(net: Net, budget: Budget) -> tuple[StateSpace, float]:
    t0 = time.perf_counter()
    ss = explore(compile_net(net), budget)
    return ss, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("models", nargs="*")
    ap.add_argument("--max-states", type=int, default=3_000_000)
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--queries", action="store_true", help="reduce_for_query per formula")
    args = ap.parse_args()
    with (CORPUS / "mcc" / "ANSWERS.tsv").open() as fh:
        rows = list(csv.DictReader(fh, delimiter="\t"))
    if args.models:
        rows = [r for r in rows if r["model"] in args.models]
    if args.queries:
        queries(rows)
        return
    budget = Budget(max_states=args.max_states, timeout=args.timeout, keep_edges=False)
    print("model | P | T | P red | T red | reduce s | states | s | states red | s red | deadlock")
    totals = [0, 0, 0, 0]
    for row in sorted(rows, key=lambda r: r["model"]):
        net = load_pnml(str(CORPUS / "mcc" / row["model"] / "model.pnml"))
        t0 = time.perf_counter()
        r = reduce(net, preserve="deadlock")
        t_red = time.perf_counter() - t0
        ss, t_o = run(net, budget)
        verdict = "-"
        found: bool | None = None
        steps: list[str] = []
        if r.net.places:
            rs, t_r = run(r.net, budget)
            red_states = str(rs.n_states) if rs.complete else f">{rs.n_states}"
            if rs.complete or len(rs.dead):
                found = len(rs.dead) > 0
                if found:
                    steps = [r.net.transitions[t].name for t in rs.path(int(rs.dead[0]))]
        else:  # one marking, dead iff no transition is left (the explorer needs a place)
            red_states, t_r, found = "1", 0.0, not r.net.transitions
        if found is not None:
            verdict = "ok" if found == (row["ReachabilityDeadlock"] == "TRUE") else "WRONG"
            if found:
                m = replay(net, r.lift(steps))[-1]
                verdict += "" if not enabled_transitions(net, m) else " (witness not dead!)"

        def states(s: StateSpace) -> str:
            return str(s.n_states) if s.complete else f">{s.n_states}"

        print(
            f"{row['model']} | {len(net.places)} | {len(net.transitions)} | "
            f"{len(r.net.places)} | {len(r.net.transitions)} | {t_red:.2f} | "
            f"{states(ss)} | {t_o:.1f} | {red_states} | {t_r:.1f} | {verdict}",
            flush=True,
        )
        print(f"    {', '.join(f'{n} {k}' for n, k in r.rules) or 'no rule applied'}")
        totals[0] += len(net.places)
        totals[1] += len(r.net.places)
        totals[2] += len(net.transitions)
        totals[3] += len(r.net.transitions)
    print(f"total places {totals[0]} -> {totals[1]}, transitions {totals[2]} -> {totals[3]}")


def queries(rows: list[dict[str, str]]) -> None:
    from pnl.compiler.analysis.reduce import reduce_for_query
    from pnl.compiler.formats.mcc_xml import read_labelled_properties

    exams = ["ReachabilityCardinality", "ReachabilityFireability", "CTLCardinality"]
    print("model | P | T | formulas | reachability | deadlock | bisimulation | mean P | mean T")
    for row in sorted(rows, key=lambda r: r["model"]):
        d = CORPUS / "mcc" / row["model"]
        net = load_pnml(str(d / "model.pnml"))
        classes = {"reachability": 0, "deadlock": 0, "bisimulation": 0}
        sizes: list[tuple[int, int]] = []
        for exam in exams:
            if (d / f"{exam}.xml").is_file():
                for _, q in read_labelled_properties(d / f"{exam}.xml", net):
                    r = reduce_for_query(net, q)
                    classes[r.preserve] += 1
                    sizes.append((len(r.net.places), len(r.net.transitions)))
        n = max(1, len(sizes))
        print(
            f"{row['model']} | {len(net.places)} | {len(net.transitions)} | {len(sizes)} | "
            f"{classes['reachability']} | {classes['deadlock']} | {classes['bisimulation']} | "
            f"{sum(p for p, _ in sizes) / n:.1f} | {sum(t for _, t in sizes) / n:.1f}",
            flush=True,
        )


if __name__ == "__main__":
    main()
