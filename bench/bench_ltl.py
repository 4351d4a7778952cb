"""Benchmark: every LTLCardinality file of the MCC corpus against the contest's answers.

    python bench/bench_ltl.py                 # every model below the large tier
    python bench/bench_ltl.py --large         # the large tier too (about 2 million states)
    python bench/bench_ltl.py --only Dekker-PT-010 --formula-timeout 30

Each model runs in a fresh subprocess: its reachability graph is explored with the edges kept
(as ``pnl.compiler.analysis.verify`` explores: abstraction, P-semiflow bounds for the packing), then
each of its 16 formulas is checked by :func:`pnl.compiler.analysis.ltl.check_ltl` and compared with
``oracle/<Model>-LTLC.out``.  Printed per model: states, exploration seconds, LTL seconds
(all 16 formulas), answered / wrong / unknown, the largest Büchi automaton and product; then
the totals and the ratio of LTL time to exploration time (the only peer in the run: no other
LTL checker is installed here).  Wrong answers must be 0; an unknown is a budget that ran out
(the reason is printed).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
from corpus_files import corpus_dir  # noqa: E402

CORPUS = corpus_dir()  # tests/corpus/, or $PNL_CORPUS
LARGE = {"Kanban-PT-00005", "Railroad-PT-010", "SharedMemory-PT-000010"}


def run_one(model: str, formula_timeout: float, max_states: int) -> dict[str, Any]:
    from pnl.compiler.analysis.abstraction import abstract
    from pnl.compiler.analysis.invariants import invariants
    from pnl.compiler.analysis.ltl import Limits, check_ltl
    from pnl.compiler.analysis.statespace import Budget, compile_net, explore
    from pnl.compiler.formats.mcc_oracle import oracle_path, read_oracle
    from pnl.compiler.formats.mcc_xml import read_labelled_properties
    from pnl.compiler.formats.pnml_read import read_pnml_ids

    d = CORPUS / "mcc" / model
    net, ids = read_pnml_ids(str(d / "model.pnml"))
    t0 = time.monotonic()
    a = abstract(net)
    sb = invariants(a.net, timeout=2.0).structural_bounds(a.net)
    cn = compile_net(a.net, a.uncapped, bounds=[sb.get(p) for p in range(len(a.net.places))])
    ss = explore(cn, Budget(max_states=max_states, keep_edges=True))
    t_explore = time.monotonic() - t0
    answers = read_oracle(oracle_path(d, "LTLCardinality"))
    rows = []
    t1 = time.monotonic()
    for label, q in read_labelled_properties(d / "LTLCardinality.xml", net, ids):
        assert q.formula is not None
        r = check_ltl(ss, q.formula, limits=Limits(timeout=formula_timeout))
        expected = answers.get(label)
        rows.append(
            {
                "label": label,
                "status": r.status,
                "expected": expected,
                "wrong": r.status != "unknown" and (r.status == "holds") != expected,
                "reason": r.reason,
                "automaton": r.automaton_states,
                "product": r.product_states,
                "seconds": round(r.seconds, 3),
            }
        )
    return {
        "model": model,
        "states": ss.n_states,
        "complete": ss.complete,
        "explore_s": round(t_explore, 2),
        "ltl_s": round(time.monotonic() - t1, 2),
        "rows": rows,
    }


def models(large: bool, only: list[str]) -> list[str]:
    sizes: dict[str, int] = {}
    for line in (CORPUS / "mcc" / "ANSWERS.tsv").read_text().splitlines()[1:]:
        cols = line.split("\t")
        sizes[cols[0]] = int(cols[3]) if cols[3].isdigit() else 10**9
    names = [d.name for d in (CORPUS / "mcc").iterdir() if (d / "LTLCardinality.xml").is_file()]
    if only:
        names = [n for n in names if n in only]
    elif not large:
        names = [n for n in names if n not in LARGE]
    return sorted(names, key=lambda n: (sizes.get(n, 10**9), n))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--large", action="store_true", help="include the large tier")
    ap.add_argument("--only", nargs="*", default=[], help="these models only")
    ap.add_argument("--formula-timeout", type=float, default=300.0)
    ap.add_argument("--max-states", type=int, default=3_000_000)
    ap.add_argument("--one", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        print(json.dumps(run_one(args.one, args.formula_timeout, args.max_states)))
        return 0
    print(
        f"{'model':38} {'states':>9} {'explore s':>9} {'ltl s':>8} {'ok':>3} {'wrong':>5} "
        f"{'unk':>3} {'max aut':>7} {'max product':>11}"
    )
    tot = {"n": 0, "ok": 0, "wrong": 0, "unknown": 0, "explore": 0.0, "ltl": 0.0}
    for m in models(args.large, args.only):
        cmd = [sys.executable, __file__, "--one", m, "--formula-timeout"]
        cmd += [str(args.formula_timeout), "--max-states", str(args.max_states)]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            print(f"{m:38} failed: {proc.stderr.strip().splitlines()[-1:]}")
            tot["n"] += 16
            tot["unknown"] += 16
            continue
        res = json.loads(proc.stdout)
        rows = res["rows"]
        ok = sum(r["status"] != "unknown" and not r["wrong"] for r in rows)
        wrong = sum(r["wrong"] for r in rows)
        unk = sum(r["status"] == "unknown" for r in rows)
        tot["n"] += len(rows)
        tot["ok"] += ok
        tot["wrong"] += wrong
        tot["unknown"] += unk
        tot["explore"] += res["explore_s"]
        tot["ltl"] += res["ltl_s"]
        print(
            f"{m:38} {res['states']:>9} {res['explore_s']:>9.2f} {res['ltl_s']:>8.2f} {ok:>3} "
            f"{wrong:>5} {unk:>3} {max(r['automaton'] for r in rows):>7} "
            f"{max(r['product'] for r in rows):>11}",
            flush=True,
        )
        for r in rows:
            if r["wrong"] or r["status"] == "unknown":
                print(f"    {r['label']}: {r['status']} (contest: {r['expected']}) {r['reason']}")
    n = max(1, tot["n"])
    print(
        f"total: {tot['n']} formulas, answered {tot['ok'] + tot['wrong']} "
        f"({100 * (tot['ok'] + tot['wrong']) / n:.1f} %), right {tot['ok']}, "
        f"wrong {tot['wrong']}, unknown {tot['unknown']}; exploration {tot['explore']:.1f} s, "
        f"LTL {tot['ltl']:.1f} s (LTL / exploration = {tot['ltl'] / max(tot['explore'], 1e-9):.2f})"
    )
    return 1 if tot["wrong"] else 0


if __name__ == "__main__":
    sys.exit(main())
