"""Benchmark: deadlock checking with and without stubborn sets (pnl.compiler.analysis.stubborn).

    python bench/bench_reduction.py                 # philosophers 20 and 50, Robot 3
    python bench/bench_reduction.py --phil 20 --budget 500000

* ``E F deadlock`` on the dining philosophers of ``bench/bench_verify.py`` (left fork then
  right fork; one deadlock, every philosopher holding a left fork, at depth N): the
  reduced on-the-fly search against the plain one (``Budget.stop`` at the first dead
  marking), both breadth first, the plain one with a state budget so that it ends; then the
  whole query through ``check_queries`` (what ``pnlc verify --query 'EF deadlock'`` runs).
* Robot 3 (``models/dual_arm/robot3.pnl``): ``verify(..., Options(deadlock_only=True))``
  with and without reduction (deadlock freedom with the declared final markings and host
  waits; the full space has 2,818,008 markings).
* Robot 3 and Robot 4, deadlock freedom and every declared property:
  ``verify(..., Options(safety_only=True))`` (``pnlc verify --safety-only``: each verdict
  on its reduced space) against ``Options(liveness=False, reduction=False)`` (``pnlc verify
  --no-liveness --no-reduction``: the full exploration, Robot 4 with ``--max-states
  12000000``); then ``models/dual_arm/two_cells.pnl`` the same way, both with the
  default budget of 3,000,000 markings (``--no-cells`` skips it): its full space is out of
  reach, and with the reductions deadlock freedom is proved by the state equation and
  inductive invariants (``pnl.compiler.analysis.invariant_proof``).
* ``A G F p`` (LTL without X) on the LTL-X stubborn-set graph
  (``pnl.compiler.analysis.stubborn_ltl``) against the full graph: ``steps-N`` (a visible
  cycle beside N - 1 independent one-step processes) and ``philosophers-N`` (cyclic
  processes: the cycle proviso expands most markings fully there).

Each line: stored markings, seconds, peak resident memory, the answer; then the ratios.
Every measurement runs in a fresh subprocess.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "bench"))


def child(kind: str, arg: str, reduced: bool, budget: int) -> dict[str, object]:
    import time

    from pnl.compiler.analysis.statespace import Budget, compile_net, explore
    from pnl.compiler.analysis.stubborn import Stubborn, deadlock_stop, explore_reduced

    if kind == "phil":
        from bench_verify import philosophers

        net = philosophers(int(arg))
        cn = compile_net(net)
        t0 = time.perf_counter()
        b = Budget(max_states=budget, keep_edges=False)
        if reduced:
            ss = explore_reduced(cn, b, stop_at_deadlock=True)
        else:
            b = Budget(max_states=budget, keep_edges=False, stop=deadlock_stop(Stubborn(cn)))
            ss = explore(cn, b)
        dt = time.perf_counter() - t0
        answer = ss.reason if ss.hit is None else f"deadlock at depth {len(ss.path(ss.hit))}"
        return {"stored": ss.n_states, "seconds": dt, "answer": answer}
    if kind == "query":
        from bench_verify import philosophers

        from pnl.compiler.analysis.query import QueryOptions, check_queries
        from pnl.formula import parse_query

        net = philosophers(int(arg))
        t0 = time.perf_counter()
        opts = QueryOptions(max_states=budget, reduction=reduced)
        (r,) = check_queries(net, [parse_query("EF deadlock", net)], opts)
        dt = time.perf_counter() - t0
        wit = "no witness" if r.witness is None else f"witness of {len(r.witness)} steps"
        return {"stored": None, "seconds": dt, "answer": f"{r.status}, {wit}"}
    if kind == "ltl":
        return _ltl_child(arg, reduced)
    import pnl
    from pnl.compiler.analysis.verify import Options, verify

    if kind == "safety":
        net = pnl.load(str(ROOT / arg))
        t0 = time.perf_counter()
        opts = Options(max_states=budget, liveness=False, reduction=reduced, safety_only=reduced)
        rep = verify(net, opts)
        dt = time.perf_counter() - t0
        if reduced:
            stored = rep.reduction_json()["stored"]
        else:
            stored = rep.space.n_states
        verdicts = [rep.deadlock_free.status] + [v.status for _, _, v in rep.properties]
        answer = f"deadlock + properties: {' '.join(verdicts)}; bounded {rep.bounded.status}"
        return {"stored": stored, "seconds": dt, "answer": answer}
    net = pnl.load(str(ROOT / arg))
    t0 = time.perf_counter()
    rep = verify(net, Options(deadlock_only=True, reduction=reduced, max_states=budget))
    dt = time.perf_counter() - t0
    v = rep.deadlock_free
    stored = rep.reduced.n_states if rep.reduced is not None else rep.space.n_states
    extra = {k: v.extra.get(k) for k in ("dead_markings", "final_dead_markings")}
    return {"stored": stored, "seconds": dt, "answer": f"{v.status} {extra}"}


def _steps_net(n: int):  # type: ignore[no-untyped-def]
    """Process 0 cycles a0 -> b0 -> a0 (visible); processes 1 to n - 1 each do one step."""
    from pnl.build import NetBuilder

    b = NetBuilder(f"steps-{n}")
    for i in range(n):
        b.place(f"a{i}", 1)
        b.place(f"b{i}")
        b.transition(f"go{i}", pre={f"a{i}": 1}, post={f"b{i}": 1})
    b.transition("back0", pre={"b0": 1}, post={"a0": 1})
    return b.build()


def _ltl_child(arg: str, reduced: bool) -> dict[str, object]:
    """``A G F`` of the first place's successor on the LTL-X graph or the full one."""
    import time

    from bench_verify import philosophers

    from pnl.compiler.analysis.ltl import check_ltl
    from pnl.compiler.analysis.predicates import holds_on
    from pnl.compiler.analysis.statespace import Budget, compile_net, explore
    from pnl.compiler.analysis.stubborn_ltl import check_ltl_reduced
    from pnl.ir import Compare
    from pnl.temporal import All, Atom, Finally, Globally

    kind, n = arg.split("-")
    net = _steps_net(int(n)) if kind == "steps" else philosophers(int(n))
    place = net.place_names.index("b0" if kind == "steps" else "eat0")
    f = All(Globally(Finally(Atom(Compare(((place, 1),), ">=", 1)))))
    cn = compile_net(net)
    t0 = time.perf_counter()
    if reduced:

        def truth(p, rows, dead):  # type: ignore[no-untyped-def]
            return holds_on(p.pred, rows)

        got = check_ltl_reduced(cn, f, truth, 10_000_000)
        assert got is not None
        r, stored = got
    else:
        ss = explore(cn, Budget(keep_edges=True))
        r, stored = check_ltl(ss, f), ss.n_states
    return {"stored": stored, "seconds": time.perf_counter() - t0, "answer": r.status}


def run(kind: str, arg: str, reduced: bool, budget: int) -> dict[str, object]:
    cmd = [sys.executable, __file__, "--child", kind, arg, str(int(reduced)), str(budget)]
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    res: dict[str, object] = json.loads(out.strip().splitlines()[-1])
    return res


def _child_json(kind: str, arg: str, reduced: bool, budget: int) -> str:
    import resource

    res = child(kind, arg, reduced, budget)
    res["peak_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return json.dumps(res)


def line(label: str, r: dict[str, object]) -> str:
    stored = "—" if r["stored"] is None else f"{r['stored']:,}"
    mb = f"{r['peak_mb']:7.0f} MB"
    return f"  {label:<14} {stored:>12} markings  {r['seconds']:8.3f} s  {mb}  {r['answer']}"


def ratios(red: dict[str, object], full: dict[str, object]) -> str:
    stored = int(red["stored"]) / int(full["stored"])  # type: ignore[call-overload]
    speed = float(full["seconds"]) / float(red["seconds"])  # type: ignore[arg-type]
    mem = float(full["peak_mb"]) / float(red["peak_mb"])  # type: ignore[arg-type]
    return (
        f"  stored {100 * stored:.2f} % of the full space; {speed:.1f}x faster; "
        f"{mem:.1f}x less peak memory"
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--phil", type=int, nargs="*", default=[20, 50])
    ap.add_argument("--budget", type=int, default=1_000_000, help="unreduced state budget")
    ap.add_argument("--no-robot", action="store_true")
    ap.add_argument("--no-cells", action="store_true", help="skip two_cells.pnl")
    ap.add_argument("--ltl", nargs="*", default=["steps-16", "philosophers-6"])
    ap.add_argument("--child", nargs=4, help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        kind, arg, red, budget = args.child
        print(_child_json(kind, arg, red == "1", int(budget)))
        return
    for n in args.phil:
        print(f"philosophers-{n}: E F deadlock, breadth first, stopped at the first deadlock")
        red = run("phil", str(n), True, 10_000_000)
        full = run("phil", str(n), False, args.budget)
        print(line("stubborn sets", red))
        print(line("plain", full))
        print(
            f"  stored ratio {int(red['stored']) / int(full['stored']):.5f}"  # type: ignore[call-overload]
            f"{' (plain hit its budget)' if 'budget' in str(full['answer']) else ''}"
        )
        q = run("query", str(n), True, 10_000_000)
        print(line("check_queries", q))
    if not args.no_robot:
        model = "models/dual_arm/robot3.pnl"
        print(f"{model}: deadlock freedom (verify --deadlock-only)")
        red = run("robot", model, True, 3_000_000)
        full = run("robot", model, False, 3_000_000)
        print(line("stubborn sets", red))
        print(line("plain", full))
        print(ratios(red, full))
        for model, budget in (("robot3.pnl", 3_000_000), ("robot4.pnl", 12_000_000)):
            path = f"models/dual_arm/{model}"
            print(f"{path}: deadlock freedom and the declared properties")
            red = run("safety", path, True, 3_000_000)
            full = run("safety", path, False, budget)
            print(line("--safety-only", red))
            print(line("full", full))
            print(ratios(red, full))
    for arg in args.ltl:
        print(f"{arg}: A G F (LTL without X), the LTL-X stubborn-set graph against the full one")
        red = run("ltl", arg, True, 0)
        full = run("ltl", arg, False, 0)
        print(line("stubborn sets", red))
        print(line("full graph", full))
        print(ratios(red, full))
    if not args.no_cells:
        path = "models/dual_arm/two_cells.pnl"
        print(f"{path}: deadlock freedom and the declared properties")
        print(line("--safety-only", run("safety", path, True, 3_000_000)))
        print(line("full", run("safety", path, False, 3_000_000)))


if __name__ == "__main__":
    main()
