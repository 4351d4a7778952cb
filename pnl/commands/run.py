"""``pnlc run MODEL``: a timed run of a model without host connections, or a witness replay.

* ``pnlc run MODEL [--until T] [--seed S] [--policy order|random] [--trace OUT.jsonl]``
  runs the interpreter of :mod:`pnl.runtime` (semantics in ``docs/runtime.md``)
  and prints why it stopped and the statistics (``--json`` for JSON).
* ``pnlc run MODEL --replay WITNESS`` replays a firing sequence (a JSON file
  from ``pnlc verify``, a text file, or ``T1,T2,...``) with the atomic untimed
  rule and reports the first step that is not enabled (exit 1), if any.

A model with host places, guards or actions needs its host program (the
robot runs through its own entry point): ``pnlc run`` refuses it with an
error at the first host connection (exit 2).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pnl.commands.load import load_model
from pnl.commands.replay_input import replay_steps
from pnl.diagnostics import Diagnostic, PnlError
from pnl.exitcodes import Exit
from pnl.firing import UNKNOWN_STEP, Replay
from pnl.ir import Net, evaluate
from pnl.runtime import (
    DEFAULT_MAX_FIRINGS_PER_INSTANT,
    POLICIES,
    JsonlTrace,
    SimulationError,
    Simulator,
    ZenoError,
    host_connections,
    replay_witness,
)
from pnl.runtime.replay import is_abstract_step
from pnl.span import NO_SPAN, Source, Span

DEFAULT_MAX_FIRINGS = 1_000_000


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "run",
        help="run a model with the timed interpreter, or replay a witness",
        description="Run a .pnl model (without host connections) with the timed interpreter, "
        "or replay a firing sequence with --replay.",
    )
    p.add_argument(
        "model",
        help=".pnl or .pnml file, or compiled IR (.json from pnlc compile --target runtime)",
    )
    p.add_argument("--net", help="the root net to use when the file has several")
    p.add_argument("--until", type=int, metavar="T", help="stop at time T (ticks)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="PRNG seed (default 0)")
    p.add_argument(
        "--policy",
        choices=POLICIES,
        default="order",
        help="conflicts among equal priorities: declared order (default) or seeded random",
    )
    p.add_argument(
        "--max-firings",
        type=int,
        metavar="N",
        help=f"stop after N firings (default {DEFAULT_MAX_FIRINGS:,} when --until is not given)",
    )
    p.add_argument(
        "--max-per-instant",
        type=int,
        default=DEFAULT_MAX_FIRINGS_PER_INSTANT,
        metavar="N",
        help="firings allowed in one instant before the run fails as zeno "
        f"(default {DEFAULT_MAX_FIRINGS_PER_INSTANT:,})",
    )
    p.add_argument("--trace", metavar="OUT.jsonl", help="write every event as JSON Lines")
    p.add_argument("--json", action="store_true", help="print the result and statistics as JSON")
    p.add_argument("-q", "--quiet", action="store_true", help="print only the summary line")
    p.add_argument(
        "--replay",
        metavar="WITNESS",
        help="replay a firing sequence (file or comma-separated names) instead of running",
    )
    p.add_argument("--property", help="with --replay: the property whose witness to replay")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    net = load_model(args.model, args.net)
    try:
        if args.replay is not None:
            return _replay(net, args)
        return _run(net, args)
    except ZenoError as err:
        hint = ""
        if not net.is_timed:
            hint = (
                "; this net has no timed transition, so every firing happens at time 0: "
                "bound the run with --max-firings N (N <= --max-per-instant) or raise "
                "--max-per-instant"
            )
        else:
            hint = "; raise the limit with --max-per-instant if this is intended"
        _fail(err.detail + hint, err.span)
        return Exit.ERROR
    except SimulationError as err:
        _fail(err.message, err.span)
        return Exit.ERROR


_ABSTRACTION_RULE = "abstraction rule: timed transitions split into start/finish"


def _replay(net: Net, args: argparse.Namespace) -> int:
    names = replay_steps(args.replay, args.property)
    known = {t.name for t in net.transitions}
    note = ""
    if any(n not in known and is_abstract_step(n) for n in names):
        result = _replay_abstract(net, names)
        note = f" ({_ABSTRACTION_RULE})"
    else:
        result = replay_witness(net, names)
    if result.ok:
        message = f"all {len(names)} steps enabled{note}; final marking "
        message += net.marking_text(result.markings[-1])
    else:
        message = result.detail + note
    if args.json:
        print(
            json.dumps(
                {
                    "net": net.name,
                    "steps": len(names),
                    "ok": result.ok,
                    "failed_step": result.failed_step,
                    "message": message,
                    "final_marking": dict(zip(net.place_names, result.markings[-1], strict=True)),
                },
                indent=2,
            )
        )
    elif result.ok:
        print(f"replay: net {net.name}: {message}")
    else:
        print(f"replay: net {net.name}: not replayable: {message}")
    return Exit.OK if result.ok else Exit.VIOLATED


def _replay_abstract(net: Net, names: list[str]) -> Replay:
    """A witness with ``T:start`` / ``T:finish`` / ``host:`` steps (``pnlc verify`` on a timed
    or hosted model): replayed with the rule of the verifier's untimed abstraction."""
    from pnl.compiler.analysis.replay import replay_abstract

    result = replay_abstract(net, names)
    if result.reason == UNKNOWN_STEP:
        raise SimulationError(
            f"witness {result.detail}: not a transition nor a step of the abstraction"
        )
    return result


def _run(net: Net, args: argparse.Namespace) -> int:
    main = Path(args.model).resolve()
    connections = sorted(
        host_connections(net), key=lambda c: Path(c[0].file).resolve() != main
    )  # the model's own file first (stable: source order within each group)
    if connections:
        span, what = connections[0]
        more = f" (and {len(connections) - 1} more)" if len(connections) > 1 else ""
        _fail(
            f"{what}{more}: this model needs a host program, which pnlc run does not "
            "provide; run it with its host (pnl.runtime.Simulator with a pnl.runtime.Host; "
            "the dual-arm robot: pnlc robot), or replay a witness with --replay",
            span,
        )
        return Exit.ERROR
    max_firings = args.max_firings
    if max_firings is None and args.until is None:
        max_firings = DEFAULT_MAX_FIRINGS
    try:
        trace = JsonlTrace(args.trace) if args.trace else None
    except OSError as err:
        _fail(f"cannot write the trace {args.trace}: {err.strerror or err}", NO_SPAN)
        return Exit.ERROR
    try:
        sim = Simulator(
            net,
            seed=args.seed,
            policy=args.policy,
            max_firings_per_instant=args.max_per_instant,
            trace=trace,
        )
        result = sim.run(until=args.until, max_firings=max_firings)
    except BaseException:
        if trace is not None:
            trace.abort()
        raise
    if trace is not None:
        trace.close()
    stats = sim.stats()
    finals = [f.name for f in net.finals if evaluate(f.predicate, sim.marking)]
    if result.reason == "quiescent":
        if finals:
            why = f"dead in the declared final marking {finals[0]}"
        elif net.finals:
            why = "dead: no transition enabled, none in flight (no declared final marking holds)"
        else:
            why = "dead: no transition enabled, none in flight"
    elif result.reason == "until":
        why = f"time limit {args.until} reached"
    else:
        why = f"firing limit {max_firings} reached"
    if args.json:
        out = {
            "reason": result.reason,
            "now": result.now,
            "firings": result.firings,
            "seed": args.seed,
            "policy": args.policy,
            "finals_holding": finals,
            "marking": dict(zip(net.place_names, sim.marking, strict=True)),
            "stats": stats.as_dict(),
        }
        if args.trace:
            out["trace"] = args.trace
        print(json.dumps(out, indent=2))
        return Exit.OK
    print(
        f"run: net {net.name}: stopped at time {result.now} after {result.firings} firings: {why}"
    )
    if not args.quiet:
        print(f"final marking: {net.marking_text(sim.marking)}")
        print(stats.render())
        if args.trace:
            print(f"trace: {args.trace} ({trace.count if trace else 0} records)")
    return Exit.OK


def _fail(message: str, span: Span) -> None:
    """Print ``message`` as a diagnostic at ``span`` (with its source line when readable)."""
    if span.line < 1:
        sys.stderr.write(f"pnlc run: error: {message}\n")
        return
    sources = {}
    try:
        sources[span.file] = Source(span.file, Path(span.file).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError):
        pass
    sys.stderr.write(PnlError([Diagnostic(span, message)], sources).render() + "\n")
