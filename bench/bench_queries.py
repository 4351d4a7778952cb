"""Benchmark: the query engine on every MCC property file of the corpus, scored by the oracle.

    python bench/bench_queries.py              # every model below the large tier
    python bench/bench_queries.py --large      # also the large tier (about 2 M states each)
    python bench/bench_queries.py --only Kanban-PT-00005 --exam UpperBounds
    python bench/bench_queries.py --exam UpperBounds --compare   # state equation on and off
    python bench/bench_queries.py --compare-reductions   # every reduction on, and all off

For each model and examination (ReachabilityCardinality, ReachabilityFireability,
UpperBounds, CTLCardinality, LTLCardinality; CTL/LTLFireability where present) one fresh
subprocess reads the file, answers all its formulas with one
:func:`pnl.compiler.analysis.query.check_queries` call (default budget, plus ``--timeout`` seconds
per
file) and compares each answer with the contest's (``oracle/*.out``).  The table gives per
examination: formulas, answered, wrong (must be 0), CANNOT_COMPUTE, how many the state
equation decided (technique ``STATE_EQUATION``), and the total time of the
``check_queries`` calls.  ``--no-state-equation`` turns the LP off (``QueryOptions``);
``--compare`` runs every file both ways, each in its own subprocess, and prints both rows;
``--compare-reductions`` likewise with every reduction on (the default) and with none
(``QueryOptions(reduction=False, state_equation=False)``, ``pnlc verify --no-reduction``).
The columns ``stubborn`` and ``struct`` count the answers found with stubborn sets
(``STUBBORN_SETS``) and on a structurally reduced net (``STRUCTURAL_REDUCTION``).

Then the shallow-witness case: on Kanban-PT-00005 (2.5 M markings), ``E F`` of the exact
marking of a state found at depth 10, answered on the fly, against the full exploration of
the state space (edges not stored) in the same run: the ratio is the point of on-the-fly.
"""

from __future__ import annotations

import argparse
import csv
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from corpus_files import corpus_dir  # noqa: E402

CORPUS = corpus_dir()  # tests/corpus/, or $PNL_CORPUS
MCC = CORPUS / "mcc"
EXAMS = [
    "ReachabilityCardinality",
    "ReachabilityFireability",
    "UpperBounds",
    "CTLCardinality",
    "CTLFireability",
    "LTLCardinality",
    "LTLFireability",
]
LARGE = {"Kanban-PT-00005", "Railroad-PT-010", "SharedMemory-PT-000010"}


def one(
    model: str, exam: str, timeout: float | None, lp: bool = True, reduction: bool = True
) -> dict[str, object]:
    """Answer one property file (run in a subprocess)."""
    from pnl.compiler.analysis.query import QueryOptions, check_queries
    from pnl.compiler.formats.mcc_oracle import oracle_path, read_oracle
    from pnl.compiler.formats.mcc_xml import read_labelled_properties
    from pnl.compiler.formats.pnml_read import load_pnml

    d = MCC / model
    net = load_pnml(str(d / "model.pnml"))
    labelled = read_labelled_properties(d / f"{exam}.xml", net)
    oracle = read_oracle(oracle_path(d, exam))
    t0 = time.monotonic()
    opts = QueryOptions(timeout=timeout, state_equation=lp, reduction=reduction)
    results = check_queries(net, [q for _, q in labelled], opts)
    seconds = time.monotonic() - t0
    wrong: list[str] = []
    unknown = 0
    for (label, q), r in zip(labelled, results, strict=True):
        if r.status == "unknown":
            unknown += 1
            continue
        got = r.value if q.logic == "bound" else r.status == "holds"
        if label in oracle and got != oracle[label]:
            wrong.append(f"{label}: {got} vs {oracle[label]}")
    return {
        "n": len(results),
        "unknown": unknown,
        "wrong": wrong,
        "seconds": seconds,
        "lp": sum("STATE_EQUATION" in r.techniques for r in results),
        "stubborn": sum("STUBBORN_SETS" in r.techniques for r in results),
        "struct": sum("STRUCTURAL_REDUCTION" in r.techniques for r in results),
        "reasons": sorted({r.reason or "" for r in results if r.status == "unknown"})[:3],
    }


def shallow() -> dict[str, float | int]:
    """Kanban-5: E F of a marking first met at depth 10, on the fly vs the full space."""
    import numpy as np

    from pnl.compiler.analysis.query import check_queries, prepare
    from pnl.compiler.analysis.statespace import Budget, explore
    from pnl.compiler.formats.pnml_read import load_pnml
    from pnl.ir import And, Compare
    from pnl.temporal import Atom, Exists, Finally, Query

    net = load_pnml(str(MCC / "Kanban-PT-00005" / "model.pnml"))
    prep = prepare(net)
    probe = explore(prep.compiled, Budget(max_states=200_000, keep_edges=False))
    depth = np.zeros(probe.n_states, dtype=np.int64)
    for i in range(1, probe.n_states):
        depth[i] = depth[probe.parent[i]] + 1
    target = int(np.flatnonzero(depth == 10)[0])
    m = probe.marking(target)
    pred = And(tuple(Compare(((p, 1),), "==", v) for p, v in enumerate(m)))
    query = Query("depth10", Exists(Finally(Atom(pred))), "reachability")
    t0 = time.monotonic()
    (r,) = check_queries(net, [query])
    fly = time.monotonic() - t0
    assert r.status == "holds" and r.witness is not None and len(r.witness) == 10
    t0 = time.monotonic()
    full = explore(prepare(net).compiled, Budget(keep_edges=False))
    whole = time.monotonic() - t0
    return {"on_the_fly_s": fly, "full_s": whole, "states": full.n_states, "steps": 10}


def _run_file(
    model: str,
    exam: str,
    lp: bool,
    timeout: float,
    states: dict[str, str],
    total: dict[str, dict[str, float]],
    reduction: bool = True,
) -> None:
    """Answer one file in a fresh subprocess, print its line, add it to ``total``."""
    cmd = [sys.executable, __file__, "--one", model, exam, "--timeout", str(timeout)]
    if not lp:
        cmd.append("--no-state-equation")
    if not reduction:
        cmd.append("--no-reduction")
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    key = exam if lp else f"{exam} (no LP)"
    if not reduction:
        key = f"{exam} (no reduction)"
    zero = {"files": 0, "n": 0, "ok": 0, "wrong": 0, "cc": 0, "lp": 0, "sb": 0, "st": 0, "s": 0}
    t = total.setdefault(key, dict(zero))
    t["files"] += 1
    if p.returncode != 0:
        print(f"{model:38s} {key:32s} FAILED: {p.stderr.strip()[-300:]}", flush=True)
        t["s"] += wall
        return
    r = json.loads(p.stdout)
    n, unk, wrong = int(r["n"]), int(r["unknown"]), list(r["wrong"])
    t["n"] += n
    t["ok"] += n - unk - len(wrong)
    t["wrong"] += len(wrong)
    t["cc"] += unk
    t["lp"] += int(r["lp"])
    t["sb"] += int(r["stubborn"])
    t["st"] += int(r["struct"])
    t["s"] += float(r["seconds"])
    note = f"  unknown: {r['reasons']}" if unk else ""
    print(
        f"{model:38s} {key:32s} {states.get(model, '?'):>9s} states  "
        f"{n - unk:2d}/{n} answered  {len(wrong)} wrong  {int(r['lp']):2d} by LP  "
        f"{r['seconds']:7.2f} s{note}",
        flush=True,
    )
    for w in wrong:
        print(f"    WRONG {w}", flush=True)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--large", action="store_true", help="include the large tier")
    ap.add_argument("--only", help="one model")
    ap.add_argument("--exam", help="one examination")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per property file")
    ap.add_argument("--no-shallow", action="store_true", help="skip the Kanban-5 comparison")
    ap.add_argument(
        "--no-state-equation", action="store_true", help="QueryOptions(state_equation=False)"
    )
    ap.add_argument("--compare", action="store_true", help="run each file with the LP and without")
    ap.add_argument(
        "--compare-reductions",
        action="store_true",
        help="every reduction, then none",
    )
    ap.add_argument("--no-reduction", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--shallow-only", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--one", nargs=2, metavar=("MODEL", "EXAM"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        lp, red = not args.no_state_equation, not args.no_reduction
        print(json.dumps(one(args.one[0], args.one[1], args.timeout, lp, red)))
        return 0
    if args.shallow_only:
        print(json.dumps(shallow()))
        return 0
    with (MCC / "ANSWERS.tsv").open(encoding="utf-8") as f:
        states = {r["model"]: r["states"] for r in csv.DictReader(f, delimiter="\t")}
    models = sorted(d.name for d in MCC.iterdir() if (d / "model.pnml").is_file())
    if args.only:
        models = [args.only]
    elif not args.large:
        models = [m for m in models if m not in LARGE]
    exams = [args.exam] if args.exam else EXAMS
    modes = [(True, True), (False, True)] if args.compare else [(not args.no_state_equation, True)]
    if args.compare_reductions:
        modes = [(True, True), (False, False)]
    total: dict[str, dict[str, float]] = {}
    for model in models:
        for exam in exams:
            if not (MCC / model / f"{exam}.xml").is_file():
                continue
            for lp, red in modes:
                _run_file(model, exam, lp, args.timeout, states, total, red)
    print()
    print(
        f"{'examination':32s} {'files':>5s} {'formulas':>8s} {'answered':>9s} "
        f"{'wrong':>5s} {'CANNOT_COMPUTE':>14s} {'by LP':>5s} {'stubborn':>8s} {'struct':>6s} "
        f"{'seconds':>8s}"
    )
    for key, t in total.items():
        answered = int(t["ok"] + t["wrong"])
        share = 100 * answered / max(1, t["n"])
        print(
            f"{key:32s} {int(t['files']):5d} {int(t['n']):8d} {answered:5d} ({share:3.0f}%)"
            f" {int(t['wrong']):5d} {int(t['cc']):14d} {int(t['lp']):5d} {int(t['sb']):8d}"
            f" {int(t['st']):6d} {t['s']:8.1f}"
        )
    if not args.no_shallow and (MCC / "Kanban-PT-00005").is_dir():
        p = subprocess.run(
            [sys.executable, __file__, "--shallow-only"], capture_output=True, text=True
        )
        if p.returncode == 0:
            s = json.loads(p.stdout)
            print(
                f"\nKanban-PT-00005, E F of a marking at depth {s['steps']}: on the fly "
                f"{s['on_the_fly_s']:.2f} s, full exploration ({s['states']:,} states) "
                f"{s['full_s']:.1f} s, ratio {s['full_s'] / s['on_the_fly_s']:.0f}x"
            )
        else:
            print(f"shallow case FAILED: {p.stderr.strip()[-300:]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
