"""``pnlc verify MODEL``: state space, boundedness, deadlocks, liveness, invariants, properties.

MODEL is a ``.pnl`` or a ``.pnml`` file.  Exit codes: 0 every checked verdict holds
(boundedness, deadlock freedom, the model's properties), 1 one is violated, 2 input or usage
error, 3 one is unknown.  ``--format json`` prints one JSON object (see ``docs/verify.md``).

With ``--query FORMULA`` / ``--queries FILE.xml`` (both repeatable) only those queries are
answered (by :func:`pnl.compiler.analysis.query.check_queries`, on the fly where it can), not the
full
report; the exit code is then 1 if a query is violated, 3 if one is unknown, else 0 (an
upper bound's value is an answer, not a violation).  ``--format mcc`` prints the contest's
``FORMULA <id> TRUE|FALSE|<value>|CANNOT_COMPUTE`` lines (without queries: for the model's
declared properties).

``--deadlock-only`` checks deadlock freedom alone, on the stubborn-set reduced state space
(:mod:`pnl.compiler.analysis.stubborn`); ``--no-reduction`` turns the reduction off there, for
``E F deadlock`` queries, and for the report's fallback when the full exploration stops at
a budget (``docs/verify.md``, "Partial-order reduction").
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Any

from pnl.commands.load import load_model
from pnl.commands.replay_input import replay_steps
from pnl.compiler.analysis.invariants import semiflow_text
from pnl.compiler.analysis.query import QueryOptions, QueryResult, check_queries
from pnl.compiler.analysis.replay import replay_abstract
from pnl.compiler.analysis.statespace import Progress
from pnl.compiler.analysis.verify import Options, Report, Verdict, verify
from pnl.compiler.analysis.verify_verdict import (
    DeadTransitionsDetail,
    LivenessDetail,
    ReversibilityDetail,
    UnboundedDetail,
)
from pnl.compiler.formats.mcc_xml import read_properties
from pnl.compiler.formats.pnml_read import read_pnml_ids
from pnl.diagnostics import Diagnostic, PnlError
from pnl.exitcodes import Exit
from pnl.firing import UNKNOWN_STEP
from pnl.formula import parse_query, property_query
from pnl.ir import Net
from pnl.span import Span
from pnl.temporal import Query


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "verify", help="explore the state space and check boundedness, deadlocks, properties"
    )
    p.add_argument("model", help=".pnl or .pnml file")
    p.add_argument("--net", help="the root net to use when a file has several")
    p.add_argument("--format", choices=("text", "json", "mcc"), default="text")
    p.add_argument(
        "--query",
        action="append",
        default=[],
        metavar="FORMULA",
        help="answer this CTL/LTL formula only (repeatable), e.g. 'AG EF idle == 1'",
    )
    p.add_argument(
        "--queries",
        action="append",
        default=[],
        metavar="FILE",
        help="answer the queries of an MCC property file only (repeatable)",
    )
    p.add_argument("--max-states", type=int, default=Options.max_states, metavar="N")
    p.add_argument(
        "--max-edges",
        type=int,
        default=None,
        metavar="N",
        help="edges stored for liveness, CTL and LTL (about 10 bytes each; default "
        f"{Options.max_stored_edges:,}, with queries {QueryOptions.max_stored_edges:,})",
    )
    p.add_argument("--timeout", type=float, default=None, metavar="S")
    p.add_argument(
        "--max-memory",
        type=int,
        default=4000,
        metavar="MB",
        help="memory the exploration may add to the process, measured as resident set size "
        "(default 4000 MB)",
    )
    p.add_argument(
        "--untimed",
        action="store_true",
        help="judge the plain untimed net (timed transitions atomic, priorities off)",
    )
    p.add_argument("--no-liveness", action="store_true", help="skip liveness (no edges stored)")
    p.add_argument(
        "--no-reduction",
        action="store_true",
        help="no reductions: no partial-order reduction (deadlock verdicts and deadlock "
        "queries on the full state space) and no state-equation proofs (see docs/verify.md)",
    )
    p.add_argument(
        "--deadlock-only",
        action="store_true",
        help="check deadlock freedom only (on the stubborn-set reduced state space, or by the "
        "state equation refined with inductive invariants, unless --no-reduction); the exit "
        "code is its verdict's",
    )
    p.add_argument(
        "--safety-only",
        action="store_true",
        help="check deadlock freedom and the model's properties, each on its reduced state "
        "space (no liveness; boundedness only where P-semiflows, the state equation, "
        "inductive invariants or a quick coverability look decide it)",
    )
    p.add_argument(
        "--replay",
        metavar="WITNESS",
        help="replay a witness instead of verifying: comma-separated steps, a witness file "
        "(text or the JSON of pnlc verify) or a pnlc run trace; exit 1 at a step not enabled, "
        "2 at a step that names nothing",
    )
    p.add_argument("--property", help="with --replay: the property whose witness to replay")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument(
        "--witness-html",
        metavar="OUT.html",
        help="write a web page playing the first violated verdict's witness (pnlc animate)",
    )
    p.set_defaults(func=run)


def _usage(msg: str) -> PnlError:
    return PnlError([Diagnostic(Span("pnlc verify", 0, 0, 0, 0), msg)])


def run(args: argparse.Namespace) -> int:
    if args.max_states is not None and args.max_states < 1:
        raise _usage("--max-states must be >= 1")
    if args.timeout is not None and not (math.isfinite(args.timeout) and args.timeout > 0):
        raise _usage("--timeout must be a finite number of seconds > 0 (omit it for no limit)")
    if args.max_memory < 1 or (args.max_edges is not None and args.max_edges < 0):
        raise _usage("--max-memory must be >= 1 and --max-edges >= 0")
    net = load_model(args.model, args.net)
    if args.replay is not None:
        return _replay(args, net)
    progress = _progress(args)
    if args.query or args.queries or args.format == "mcc":
        if args.deadlock_only or args.safety_only:
            raise _usage(
                "--deadlock-only and --safety-only are for the report, not with queries or "
                "--format mcc"
            )
        return _run_queries(args, net, progress)
    opts = _options(args)
    with _checking(progress):
        report = verify(net, opts, progress)
    if args.format == "json":
        print(json.dumps(report.to_json(), indent=1))
    else:
        print(render(report))
    if args.witness_html:
        _witness_page(report, args.witness_html)
    code: int = report.exit_code()
    return code


def _replay(args: argparse.Namespace, net: Net) -> int:
    """``--replay``: print the markings along the witness, or why it fails."""
    steps = replay_steps(args.replay, args.property)
    result = replay_abstract(net, steps, untimed=args.untimed)
    if not result.ok:
        sys.stderr.write(f"{args.model}: replay failed: {result.detail}\n")
        return Exit.ERROR if result.reason == UNKNOWN_STEP else Exit.VIOLATED
    for i, m in enumerate(result.markings):
        label = "initial" if i == 0 else steps[i - 1]
        print(f"{i:4d} {label:30s} {net.marking_text(m)}")
    return Exit.OK


@contextmanager
def _checking(progress: Progress | None) -> Iterator[None]:
    """Around a check reporting to ``progress``: running out of memory is a usage error,
    and the progress line is erased at the end."""
    try:
        yield
    except MemoryError:
        raise _usage("out of memory: lower --max-states") from None
    finally:
        if progress is not None:
            sys.stderr.write("\r" + " " * 70 + "\r")


def _progress(args: argparse.Namespace) -> Progress | None:
    """A progress line on a terminal's standard error (at most two a second)."""
    if args.no_progress or not sys.stderr.isatty():
        return None
    last = [0.0]

    def progress(states: int, frontier: int, depth: int) -> None:
        now = time.monotonic()
        if now - last[0] > 0.5:
            last[0] = now
            sys.stderr.write(
                f"\r  {states:>12,} states  frontier {frontier:>10,}  depth {depth:>5}"
            )
            sys.stderr.flush()

    return progress


def _options(args: argparse.Namespace) -> Options:
    """The report's options from the command line."""
    if args.deadlock_only and args.safety_only:
        raise _usage("--deadlock-only and --safety-only exclude each other")
    if args.safety_only and args.no_reduction:
        raise _usage("--safety-only needs the reductions (drop --no-reduction)")
    return Options(
        max_states=args.max_states,
        timeout=args.timeout,
        untimed=args.untimed,
        liveness=not args.no_liveness,
        max_stored_edges=Options.max_stored_edges if args.max_edges is None else args.max_edges,
        max_bytes=args.max_memory * 1_000_000,
        reduction=not args.no_reduction,
        deadlock_only=args.deadlock_only,
        safety_only=args.safety_only,
    )


def _witness_page(report: Report, path: str) -> None:
    """``--witness-html``: the page of the first violated verdict's witness."""
    from pnl.compiler.pages.animate import write_witness_page

    try:
        shown = write_witness_page(report, path)
    except OSError as err:
        raise _usage(f"cannot write {path}: {err.strerror}") from None
    note = f"witness of {shown}: {path}" if shown else "no witness, no page"
    sys.stderr.write(f"pnlc verify: --witness-html: {note}\n")


def _queries(args: argparse.Namespace, net: Net) -> list[Query]:
    """The queries of ``--query`` and ``--queries`` (the model's properties if none)."""
    out: list[Query] = []
    errors: list[PnlError] = []
    for k, text in enumerate(args.query):
        try:
            out.append(
                parse_query(text, net, source_name="--query" if k == 0 else f"--query {k + 1}")
            )
        except PnlError as e:
            errors.append(e)
    ids = None
    if args.queries and args.model.lower().endswith((".pnml", ".xml")):
        ids = read_pnml_ids(args.model)[1]
    for path in args.queries:
        try:
            out += read_properties(path, net, ids)
        except PnlError as e:
            errors.append(e)
    if errors:
        raise PnlError(
            [d for e in errors for d in e.diagnostics],
            {k: v for e in errors for k, v in e.sources.items()},
        )
    if not args.query and not args.queries:
        out = [property_query(p) for p in net.properties if p.formula is not None]
    return out


def _run_queries(args: argparse.Namespace, net: Net, progress: Any) -> int:
    queries = _queries(args, net)
    opts = QueryOptions(
        max_states=args.max_states,
        timeout=args.timeout,
        untimed=args.untimed,
        max_stored_edges=QueryOptions.max_stored_edges
        if args.max_edges is None
        else args.max_edges,
        max_bytes=args.max_memory * 1_000_000,
        state_equation=not args.no_reduction,
        reduction=not args.no_reduction,
    )
    t0 = time.monotonic()
    with _checking(progress):
        results = check_queries(net, queries, opts, progress)
    if args.format == "json":
        doc = {
            "model": net.name,
            "queries": [r.to_json() for r in results],
            "seconds": round(time.monotonic() - t0, 3),
        }
        print(json.dumps(doc, indent=1))
    elif args.format == "mcc":
        for r in results:
            print(r.mcc_line())
    else:
        for r in results:
            print(render_query(r))
    statuses = [r.status for r in results if r.logic != "bound"]
    if "violated" in statuses:
        return Exit.VIOLATED
    if "unknown" in statuses or any(r.status == "unknown" for r in results):
        return Exit.UNKNOWN
    return Exit.OK


def render_query(r: QueryResult, limit: int = 12) -> str:
    """One query's answer for people: status, value, reason, witness."""
    lines = [f"query {r.id}"]
    if r.formula != r.id:
        lines.append(f"  formula {r.formula}")
    status = r.status if r.value is None else f"{r.status}, value {r.value}"
    lines.append(f"  {status}" + (f"  ({r.reason})" if r.reason else ""))
    if r.witness is not None:
        w = r.witness
        shown = ", ".join(w[:limit]) + (f", ... ({len(w)} steps)" if len(w) > limit else "")
        lasso = f"; the cycle starts after step {r.loop}" if r.loop is not None else ""
        lines.append(f"  witness: [{shown}]{lasso}" if w else "  witness: [] (initial)")
        if len(w) > limit:
            lines.append("  replay: --replay " + ",".join(w))
    return "\n".join(lines)


def _line(name: str, v: Verdict, limit: int = 12) -> list[str]:
    out = [f"  {name:<22} {v.status}" + (f"  ({v.reason})" if v.reason else "")]
    if v.witness is not None:
        w = v.witness
        shown = ", ".join(w[:limit]) + (f", ... ({len(w)} steps)" if len(w) > limit else "")
        out.append(f"  {'':<22} witness: [{shown}]" if w else f"  {'':<22} witness: [] (initial)")
    return out


def _few(names: Sequence[str], shown: int = 6) -> str:
    """Whole names, the first ``shown`` of them, and how many more: never a name cut."""
    if len(names) <= shown:
        return ", ".join(names)
    return ", ".join(names[:shown]) + f" and {len(names) - shown} more"


def render(r: Report) -> str:
    """The human-readable report."""
    a = r.abstraction
    lines = [
        f"net {r.model.name}: {len(r.model.places)} places, {len(r.model.transitions)} transitions"
    ]
    if a.inexact_reasons:
        lines.append("  semantics: untimed abstraction: " + "; ".join(a.inexact_reasons))
    lines += _space_lines(r)
    lines += _bounded_lines(r)
    lines += _behaviour_lines(r)
    lines += _invariant_lines(r)
    for name, origin, v in r.properties:
        lines += _line(f"property {name}", v)
        if origin and not origin.endswith(":0:0"):
            lines.append(f"  {'':<22} declared at {origin}")
    return "\n".join(lines)


def _space_lines(r: Report) -> list[str]:
    """The full state space and the reduced ones."""
    if not r.full:
        why = "--deadlock-only" if r.deadlock_only else "answered on reduced spaces"
        lines = [f"  state space            not built ({why})"]
    elif r.space.complete:
        lines = [
            f"  state space            {r.space.n_states:,} markings, "
            f"{r.space.n_edges:,} edges (complete, {r.space.seconds:.2f} s)"
        ]
    else:
        lines = [
            f"  state space            incomplete: {r.space.reason} "
            f"({r.space.n_states:,} markings explored)"
        ]
    if r.reduced is None:
        return lines
    rs = r.reduced
    done = "complete" if rs.complete else (rs.reason or "incomplete")
    used = "deadlocks answered on it" if r.applied else "not decisive"
    lines.append(
        f"  reduced state space    {rs.n_states:,} markings (stubborn sets; {done}; "
        f"{used}; {rs.seconds:.2f} s)"
    )
    if r.stored_elsewhere:
        lines.append(
            f"  property spaces        {r.stored_elsewhere:,} markings stored (reductions: "
            + ", ".join(x for x in r.applied if x != "stubborn-deadlock")
            + ")"
        )
    return lines


def _bounded_lines(r: Report) -> list[str]:
    """Boundedness, the pump of an unbounded net, the largest known bound."""
    lines = _line("bounded", r.bounded)
    unbounded = r.bounded.detail
    if isinstance(unbounded, UnboundedDetail) and unbounded.pump is not None:
        pump = unbounded.pump
        lines.append(
            f"  {'':<22} unbounded: {_few(pump.places)}: after "
            f"[{_few(pump.prefix, 12)}] the cycle [{_few(pump.cycle, 12)}] "
            "can repeat forever"
        )
    known = {k: v for k, v in r.bounds.items() if v is not None}
    if known:
        mx = max(known.values())
        lines.append(
            f"  {'':<22} largest known bound: {mx}"
            f" ({_few([k for k, v in known.items() if v == mx])})"
        )
    return lines


def _behaviour_lines(r: Report) -> list[str]:
    """Deadlock freedom, liveness, quasi-liveness, reversibility."""
    lines = _line("deadlock free", r.deadlock_free)
    lines += _line("live", r.live)
    live = r.live.detail
    if isinstance(live, LivenessDetail) and live.not_live:
        lines.append(f"  {'':<22} not live: {_few(live.not_live, 12)}")
    lines += _line("quasi-live", r.quasi_live)
    dead = r.quasi_live.detail
    if isinstance(dead, DeadTransitionsDetail) and dead.dead_transitions:
        lines.append(f"  {'':<22} never fire: {_few(dead.dead_transitions, 12)}")
    lines += _line("reversible", r.reversible)
    home = r.reversible.detail
    if isinstance(home, ReversibilityDetail):
        lines.append(f"  {'':<22} home markings: {home.home_markings}")
    return lines


def _invariant_lines(r: Report) -> list[str]:
    """How many P- and T-semiflows (one P-semiflow shown), or why they are unknown."""
    inv = r.invariants
    if inv.p is not None:
        first = f"  e.g. {semiflow_text(inv.p[0], r.abstraction.net.place_names)}" if inv.p else ""
        lines = [f"  P-invariants           {len(inv.p)}" + first]
    else:
        lines = [f"  P-invariants           unknown ({inv.p_reason})"]
    if inv.t is not None:
        lines.append(f"  T-invariants           {len(inv.t)}")
    else:
        lines.append(f"  T-invariants           unknown ({inv.t_reason})")
    return lines
