"""``pnlc verify``: every analysis of a net, with honest verdicts.

:func:`verify` takes a model :class:`~pnl.ir.Net` and returns a :class:`Report`: the state
space of its untimed abstraction (:mod:`pnl.compiler.abstraction`), boundedness (exact
bounds, or an unboundedness proof from :mod:`pnl.compiler.coverability`), deadlocks (with
the shortest firing sequence), liveness and home markings (:mod:`pnl.compiler.liveness`),
P/T-semiflows (:mod:`pnl.compiler.invariants`) and every property declared in the model.

Each :class:`Verdict` is ``holds``, ``violated`` (with a witness: abstract step names that
:func:`replay` checks) or ``unknown`` (with the reason).  When the abstraction is not exact
(timing, priorities, guards, host places) a counterexample of the abstraction may not be a run
of the model, so it is reported as ``unknown`` carrying the abstract witness; ``holds`` is
always sound.  ``docs/verify.md`` states the semantics.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> r = verify(b.build())
>>> r.states, r.deadlock_free.status, r.deadlock_free.witness
(2, 'violated', ['T'])
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from pnl.compiler.abstraction import Abstraction, StepKind, abstract
from pnl.compiler.atoms import AtomContext
from pnl.compiler.coverability import Coverability, coverability
from pnl.compiler.invariants import Invariants, invariants, semiflow_text
from pnl.compiler.liveness import Liveness, analyse
from pnl.compiler.memory import peak_rss_bytes
from pnl.compiler.predicates import holds_on, places_of
from pnl.compiler.query import (
    Prepared,
    QueryOptions,
    QueryStats,
    answer_on_space,
    check_queries,
    lp_place_bounds,
    needs_graph,
    starts_of,
    step_info,
    step_names,
)
from pnl.compiler.replay import UnknownStep, replay
from pnl.compiler.state_equation import FEASIBLE, max_tokens
from pnl.compiler.statespace import (
    Budget,
    CompiledNet,
    IntArray,
    Progress,
    StateSpace,
    compile_net,
    explore,
)
from pnl.compiler.stubborn import Stubborn, deadlock_stop, explore_reduced
from pnl.exitcodes import Exit
from pnl.formula import property_query
from pnl.ir import Net, PropertyKind

HOLDS, VIOLATED, UNKNOWN = "holds", "violated", "unknown"


@dataclass
class Verdict:
    status: str
    witness: list[str] | None = None
    reason: str | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"status": self.status, "witness": self.witness}
        if self.reason is not None:
            out["reason"] = self.reason
        out.update(self.extra)
        return out


@dataclass(frozen=True)
class Options:
    max_states: int = 3_000_000
    timeout: float | None = None  # seconds for the whole verification
    untimed: bool = False  # judge the plain untimed semantics (timed transitions atomic)
    liveness: bool = True
    max_stored_edges: int = 20_000_000
    max_bytes: int | None = 4_000_000_000
    invariant_timeout: float = 2.0
    coverability_nodes: int = 100_000
    # explore every place, also host output places that the net only fills (by default they
    # are kept at their initial marking: nothing the net does depends on them)
    track_all_places: bool = False
    # the reductions: stubborn sets for the deadlock verdict where they apply (with
    # deadlock_only, or when the full exploration stops short), and the state equation,
    # which may decide properties an incomplete exploration leaves open (docs/verify.md)
    reduction: bool = True
    # only deadlock freedom: no liveness, no properties; the exit code is the deadlock
    # verdict's; with reduction the full state space is not built
    deadlock_only: bool = False
    # deadlock freedom and the properties, each on its reduced space (no liveness;
    # boundedness only where P-semiflows, the state equation or a quick coverability
    # decide it, and it counts for the exit code only then); needs `reduction`, and
    # properties the query engine answers on the fly (else the full space is explored)
    safety_only: bool = False


@dataclass
class Report:
    model: Net
    abstraction: Abstraction
    space: StateSpace
    invariants: Invariants
    coverability: Coverability | None
    liveness: Liveness | None
    bounded: Verdict
    deadlock_free: Verdict
    live: Verdict
    quasi_live: Verdict
    reversible: Verdict
    properties: list[tuple[str, str, Verdict]]  # (name, origin, verdict)
    bounds: dict[str, int | None]
    upper_bounds: dict[str, int | None]
    seconds: float
    # the stubborn-set exploration of the deadlock verdict, if one ran; `applied` names the
    # reductions a verdict was answered with
    reduced: StateSpace | None = None
    applied: tuple[str, ...] = ()
    full: bool = True  # `space` is the full exploration (else it is `reduced`)
    deadlock_only: bool = False
    safety_only: bool = False  # boundedness counts only when decided
    stored_elsewhere: int = 0  # markings stored by the property explorations off `space`

    @property
    def states(self) -> int | None:
        return self.space.n_states if self.space.complete and self.full else None

    @property
    def edges(self) -> int | None:
        return self.space.n_edges if self.space.complete and self.full else None

    def checked(self) -> list[Verdict]:
        """The verdicts that decide the exit code: bounded, deadlock freedom, properties
        (only deadlock freedom with ``deadlock_only``)."""
        if self.deadlock_only:
            return [self.deadlock_free]
        if self.safety_only and self.bounded.status == UNKNOWN:
            return [self.deadlock_free, *(v for _, _, v in self.properties)]
        return [self.bounded, self.deadlock_free, *(v for _, _, v in self.properties)]

    def reduction_json(self) -> dict[str, Any]:
        rs = self.reduced
        return {
            "applied": list(self.applied),
            "stored": None if rs is None else rs.n_states + self.stored_elsewhere,
            "complete": None if rs is None else rs.complete,
            "seconds": None if rs is None else round(rs.seconds, 3),
        }

    def exit_code(self) -> Exit:
        statuses = [v.status for v in self.checked()]
        if VIOLATED in statuses:
            return Exit.VIOLATED
        if UNKNOWN in statuses:
            return Exit.UNKNOWN
        return Exit.OK

    def graph(self) -> Any:
        """The reachability graph as a networkx ``MultiDiGraph`` (see StateSpace)."""
        return self.space.to_networkx()

    def to_json(self) -> dict[str, Any]:
        a = self.abstraction
        names = a.net.place_names
        inv = self.invariants
        sb = inv.structural_bounds(a.net)
        tnames = [t.name for t in a.net.transitions]
        return {
            "model": self.model.name,
            "states": self.states,
            "edges": self.edges,
            "complete": self.space.complete and self.full,
            "reason": self.space.reason if self.full else _NOT_BUILT,
            "states_explored": self.space.n_states if self.full else None,
            "reduction": self.reduction_json(),
            "semantics": {
                "exact": a.exact,
                "untimed_abstraction": list(a.inexact_reasons),
                "abstract_places": [p.name for p in a.net.places[a.n_model_places :]],
            },
            "bounded": {
                **self.bounded.to_json(),
                "bounds": self.bounds,
                "upper_bounds": self.upper_bounds,
            },
            "deadlock_free": self.deadlock_free.to_json(),
            "live": self.live.to_json(),
            "quasi_live": self.quasi_live.to_json(),
            "reversible": self.reversible.to_json(),
            "invariants": {
                "p": None if inv.p is None else [semiflow_text(y, names) for y in inv.p],
                "t": None if inv.t is None else [semiflow_text(x, tnames) for x in inv.t],
                "p_reason": inv.p_reason,
                "t_reason": inv.t_reason,
                "structural_bounds": {names[p]: b for p, b in sorted(sb.items())},
            },
            "properties": [{"name": n, "origin": o, **v.to_json()} for n, o, v in self.properties],
            "seconds": round(self.seconds, 3),
            "bytes_per_state": round(self.space.bytes_per_state(), 1),
        }


_steps = step_names
_step_info = step_info
_NOT_BUILT = "the full state space was not built (the verdicts were answered on reduced spaces)"


def _counterexample(a: Abstraction, ts: Sequence[int], what: str, **extra: Any) -> Verdict:
    """``violated`` on an exact abstraction, else ``unknown`` with the abstract witness.

    An empty witness is the initial marking, which is the model's own: ``violated`` too.
    """
    steps = _steps(a, ts)
    extra = {"witness_steps": _step_info(a, ts), **extra}
    if a.exact or not steps:
        return Verdict(VIOLATED, steps, None, extra)
    return Verdict(
        UNKNOWN,
        steps,
        f"{what} in the untimed abstraction, which allows more runs than the model "
        f"({'; '.join(a.inexact_reasons)}): the model may not have this run "
        "(use --untimed to judge the untimed net)",
        extra,
    )


def verify(net: Net, options: Options = Options(), progress: Progress | None = None) -> Report:
    """Run every analysis on ``net`` within ``options``' budgets."""
    t0 = time.monotonic()
    rss0 = peak_rss_bytes()  # the memory budget counts from here

    def left() -> float | None:
        if options.timeout is None:
            return None
        return max(0.0, options.timeout - (time.monotonic() - t0))

    observed = None if options.track_all_places else observed_places(net)
    a = abstract(net, untimed=options.untimed, observed=observed)
    n_model = a.n_model_places
    move = [a.is_net_move(t) for t in range(len(a.net.transitions))]
    sure = [move[t] and t not in a.guarded for t in range(len(move))]
    inv_t = options.invariant_timeout
    if options.timeout is not None:
        inv_t = min(inv_t, options.timeout * 0.1)
    inv = invariants(a.net, timeout=inv_t)
    structural = inv.structural_bounds(a.net)
    cn = compile_net(
        a.net, a.uncapped, move, sure, [structural.get(p) for p in range(len(a.net.places))]
    )
    places_to_bound = [p for p in range(len(a.net.places)) if p not in a.host_places]
    # the state equation bounds some places no P-semiflow covers (never one whose bound
    # rests on an inhibitor arc: it ignores them)
    lp_bound = (
        _lp_bounds(a, inv, [p for p in places_to_bound if p not in structural], inv_t)
        if options.reduction
        else {}
    )
    known = {**lp_bound, **structural}
    cov: Coverability | None = None
    need_cov = any(p not in known for p in places_to_bound)
    if need_cov:  # a quick look for a pump first: it caps the exploration of unbounded nets
        cov = coverability(
            a.net,
            a.uncapped,
            max_nodes=min(3_000, options.coverability_nodes, options.max_states),
            timeout=0.5 if options.timeout is None else min(0.5, options.timeout * 0.05),
        )
    max_states = options.max_states
    if cov is not None and cov.unbounded:
        max_states = min(max_states, 200_000)
    finals = a.model.finals

    def final_rows(rows: IntArray) -> np.ndarray:
        ok = np.zeros(rows.shape[0], dtype=bool)
        for f in finals:
            ok |= holds_on(f.predicate, rows)
        return ok

    only = options.deadlock_only
    prep = Prepared(a, inv, cn, AtomContext(cn, starts_of(a)))
    asked = [p for p in a.model.properties if p.kind is not PropertyKind.DEADLOCK_FREE]
    queries = [property_query(p) for p in asked] if not only else []
    # --safety-only without graph queries: every verdict on a reduction of its own, the
    # stubborn sets for deadlocks, the state equation and reachability-preserving stubborn
    # sets for the properties, the P-semiflows, the state equation and a quick coverability
    # look for boundedness
    safety = options.safety_only
    plan = safety and options.reduction and not only and not needs_graph(prep, queries)
    full = not ((only or plan) and options.reduction)  # the full state space is explored
    budget = Budget(
        max_states=max_states,
        timeout=left(),
        keep_edges=not only
        and (
            options.liveness
            or any(p.kind in (PropertyKind.CTL, PropertyKind.LTL) for p in a.model.properties)
        ),
        max_stored_edges=options.max_stored_edges,
        max_bytes=options.max_bytes,
        rss_base=rss0,
        # deadlock freedom only: stop at the first dead marking that is not final
        stop=deadlock_stop(Stubborn(cn), final_rows) if only else None,
    )
    reduced: StateSpace | None = None
    deadlock: Verdict | None = None
    applied: tuple[str, ...] = ()
    qstats = QueryStats()
    if full:
        ss = explore(cn, budget, progress)
        deadlock, decided = _deadlock_verdict(a, net, ss, final_rows)
        remaining = left()
        if (
            options.reduction
            and not decided
            and ss.reason is not None
            and "stop condition" not in ss.reason
            and (remaining is None or remaining > 0.05)
        ):
            # the full space is too big for its budget: answer deadlock freedom on the
            # reduced space, within what is left of the time and memory budgets
            reduced = _reduced(cn, options, max_states, remaining, rss0, final_rows, progress)
            verdict, decided = _deadlock_verdict(a, net, reduced, final_rows)
            if decided:
                deadlock, applied = verdict, ("stubborn-deadlock",)
    else:
        reduced = _reduced(cn, options, max_states, left(), rss0, final_rows, progress)
        deadlock, _ = _deadlock_verdict(a, net, reduced, final_rows)
        applied = ("stubborn-deadlock",)
        ss = reduced
    assert deadlock is not None
    remaining = left()
    if (
        not only
        and not plan
        and need_cov
        and not (ss.complete and full)
        and cov is not None
        and not cov.complete
        and (remaining is None or remaining > 0.2)
    ):
        # the state space is too big: try harder to decide boundedness
        cov = coverability(
            a.net,
            a.uncapped,
            max_nodes=min(options.coverability_nodes, options.max_states),
            timeout=10.0 if remaining is None else remaining,
        )
    names = a.net.place_names
    model_names = names[:n_model]

    # ---------------------------------------------------------------- bounds
    bounds: dict[str, int | None] = {n: None for n in model_names}
    upper: dict[str, int | None] = {n: None for n in model_names}
    colmax = ss.column_max()
    for p in range(n_model):
        if p in a.untracked:  # kept at its initial marking: its bound is the host's
            continue
        if p in known:
            upper[model_names[p]] = known[p]
        if cov is not None and cov.complete and p in cov.bounds:
            upper[model_names[p]] = cov.bounds[p]
    host_note = ""
    uncounted = [
        names[p]
        for p in sorted(a.host_places)
        if a.model.places[p].host.value == "in" or p in a.untracked
    ]
    if uncounted:
        host_note = "; host-controlled places are not bounded by the net: " + ", ".join(uncounted)
    if ss.complete and full:
        for p in range(n_model):
            if p in a.untracked or (p in a.host_places and a.model.places[p].host.value == "in"):
                continue
            val = int(colmax[p])
            upper[model_names[p]] = val
            if a.exact:
                bounds[model_names[p]] = val
        bounded = Verdict(HOLDS, None, None)
        if not a.exact:
            bounded.reason = "bounds are upper bounds (state space of the abstraction)"
    elif cov is not None and cov.unbounded:
        pump = cov.pump
        places = sorted(names[p] for p in cov.unbounded)
        if pump is not None:
            bounded = _counterexample(
                a,
                pump.prefix + pump.cycle,
                "unbounded",
                pump={
                    "prefix": _steps(a, pump.prefix),
                    "cycle": _steps(a, pump.cycle),
                    "places": sorted(names[p] for p in pump.places),
                },
                unbounded_places=places,
            )
        else:
            bounded = Verdict(UNKNOWN, None, "unbounded in the coverability graph, no witness")
        for p in cov.unbounded:
            if p < n_model:
                upper[model_names[p]] = None
        if cov.complete and a.exact:
            for p, b in cov.bounds.items():
                if p < n_model:
                    bounds[model_names[p]] = b
    elif cov is not None and cov.complete and not cov.unbounded:
        bounded = Verdict(HOLDS, None, "proved by the Karp-Miller coverability graph")
        if a.exact:
            for p, b in cov.bounds.items():
                if p < n_model:
                    bounds[model_names[p]] = b
    elif all(p in structural for p in places_to_bound):
        bounded = Verdict(HOLDS, None, "every place is covered by a positive P-invariant")
    elif all(p in known for p in places_to_bound):
        bounded = Verdict(
            HOLDS, None, "every place is bounded by a positive P-invariant or the state equation"
        )
    elif plan:
        bounded = Verdict(UNKNOWN, None, _NO_BOUNDS)
    else:
        why = (ss.reason if full else _NOT_BUILT) or "exploration incomplete"
        if cov is not None and cov.reason:
            why += f"; {cov.reason}"
        bounded = Verdict(UNKNOWN, None, why)
    if host_note and bounded.status == HOLDS:
        bounded.reason = (bounded.reason or "") + host_note

    # ---------------------------------------------------------------- liveness
    tnames = [t.name for t in a.net.transitions]
    lv: Liveness | None = None
    live: Verdict
    quasi: Verdict
    rev: Verdict
    if not options.liveness or only or plan:
        live = quasi = rev = Verdict(UNKNOWN, None, "liveness not requested")
    elif not ss.complete:
        live = quasi = rev = Verdict(UNKNOWN, None, ss.reason or "exploration incomplete")
    elif ss.edges is None:
        live = quasi = rev = Verdict(
            UNKNOWN,
            None,
            f"the reachability graph has {ss.n_edges} edges, more than the "
            f"{options.max_stored_edges} stored (raise --max-edges)",
        )
    else:
        lv = analyse(ss.n_states, len(tnames), ss.edges)
        per = {
            tnames[t]: {"live": lv.live[t], "quasi_live": lv.quasi_live[t]}
            for t in range(len(tnames))
        }
        not_live = [t for t in range(len(tnames)) if not lv.live[t] and move[t]]
        if not not_live and a.exact:
            live = Verdict(HOLDS, None, None, {"transitions": per})
        elif not not_live:
            live = Verdict(
                UNKNOWN,
                None,
                "live in the abstraction only: " + "; ".join(a.inexact_reasons),
                {"transitions": per},
            )
        else:
            t = not_live[0]
            live = _counterexample(
                a,
                ss.path(lv.non_live_witness[t]),
                f"{tnames[t]} can never fire again after this run",
                transition=tnames[t],
                not_live=[tnames[x] for x in not_live],
                transitions=per,
            )
            if not a.exact:
                live.reason = (
                    "liveness of the abstraction does not transfer to the model: "
                    + "; ".join(a.inexact_reasons)
                )
        dead_t = [tnames[t] for t in range(len(tnames)) if not lv.quasi_live[t] and move[t]]
        if not dead_t:
            quasi = _quasi_holds(a)
        else:
            # never firing in the over-approximation: it never fires in the model either
            quasi = Verdict(VIOLATED, None, None, {"dead_transitions": dead_t})
        if lv.reversible:
            rev = Verdict(
                HOLDS if a.exact else UNKNOWN,
                None,
                None if a.exact else "abstraction only",
                {"home_markings": lv.home_markings},
            )
        else:
            rev = Verdict(
                VIOLATED if a.exact else UNKNOWN,
                None,
                None if a.exact else "abstraction only",
                {
                    "home_markings": lv.home_markings,
                    "components": lv.components,
                    "bottom_components": lv.bottom_components,
                },
            )

    # ---------------------------------------------------------------- properties
    # every declared property but deadlock freedom (which reads finals and host waits, see
    # above) is a query of the one engine, answered on this state space
    qopts = QueryOptions(state_equation=options.reduction, timeout=left())
    if plan:
        qopts = replace(
            qopts,
            max_states=max_states,
            max_bytes=options.max_bytes,
            invariant_timeout=options.invariant_timeout,
            state_equation_after=0,  # the LP first: no exploration for what it proves
        )
        got = check_queries(net, queries, qopts, progress, prep, qstats)
        applied = (*applied, *(x for x in qstats.applied if x not in applied))
    else:
        got = answer_on_space(prep, ss, queries, qopts)
    answers = dict(zip((p.name for p in asked), got, strict=False))
    props: list[tuple[str, str, Verdict]] = []
    for prop in a.model.properties:
        if prop.kind is PropertyKind.DEADLOCK_FREE:
            props.append((prop.name, str(prop.origin), deadlock))
            continue
        if only:
            props.append((prop.name, str(prop.origin), Verdict(UNKNOWN, None, _SKIPPED)))
            continue
        r = answers[prop.name]
        extra: dict[str, Any] = {}
        if r.witness_steps is not None:
            extra["witness_steps"] = r.witness_steps
        if r.loop is not None:
            extra["loop"] = r.loop
        if r.end is not None:
            extra["marking"] = net.marking_text(r.end)
        reason = r.reason
        if reason is None and r.status == VIOLATED and prop.kind is PropertyKind.REACHABLE:
            reason = "no reachable marking satisfies it (exhaustive)"
            if "STATE_EQUATION" in r.techniques:
                reason = "no solution of the state equation satisfies it"
        props.append((prop.name, str(prop.origin), Verdict(r.status, r.witness, reason, extra)))

    return Report(
        model=net,
        abstraction=a,
        space=ss,
        invariants=inv,
        coverability=cov,
        liveness=lv,
        bounded=bounded,
        deadlock_free=deadlock,
        live=live,
        quasi_live=quasi,
        reversible=rev,
        properties=props,
        bounds=bounds,
        upper_bounds=upper,
        seconds=time.monotonic() - t0,
        reduced=reduced,
        applied=applied,
        full=full,
        deadlock_only=only,
        safety_only=plan,
        stored_elsewhere=qstats.stored,
    )


_SKIPPED = "not checked (--deadlock-only)"
_NO_BOUNDS = (
    "not proved by the P-semiflows, the state equation or a quick coverability look, and "
    "not checked further (--safety-only: the full state space was not built)"
)


def _lp_bounds(
    a: Abstraction, inv: Invariants, places: Sequence[int], seconds: float
) -> dict[int, int]:
    """The state equation's bound of each of ``places`` it bounds, within ``seconds`` in
    all (an integer program each; a time limit leaves the rest unbounded)."""
    out: dict[int, int] = {}
    if not places:
        return out
    end = time.monotonic() + seconds
    ub = lp_place_bounds(a, inv)
    for p in places:
        left = end - time.monotonic()
        if left <= 0:
            break
        r = max_tokens(a.net, [p], bounds=ub, time_limit=min(left, 1.0))
        if r.status == FEASIBLE and r.value is not None:
            out[p] = r.value
    return out


def _reduced(
    cn: CompiledNet,
    options: Options,
    max_states: int,
    timeout: float | None,
    rss0: int,
    final_rows: Any,
    progress: Progress | None,
) -> StateSpace:
    """The stubborn-set exploration for the deadlock verdict, stopped at the first dead
    marking that is not final.  Sure seeds keep the stuck markings (host waits) too.  Its
    memory budget is what the process has not used of ``options.max_bytes`` since ``rss0``
    (at least a tenth of it)."""
    max_bytes = options.max_bytes
    if max_bytes is not None:
        max_bytes = max(max_bytes // 10, max_bytes - max(0, peak_rss_bytes() - rss0))
    budget = Budget(max_states=max_states, timeout=timeout, keep_edges=False, max_bytes=max_bytes)
    return explore_reduced(cn, budget, progress, "sure", True, final_rows)


def _deadlock_verdict(
    a: Abstraction, net: Net, ss: StateSpace, final_rows: Any
) -> tuple[Verdict, bool]:
    """Deadlock freedom from the dead and stuck markings of ``ss`` (full or reduced: both
    hold every dead and stuck marking when complete), minus the declared final markings;
    ``ss.hit`` is a dead non-final marking where the exploration stopped.  Also says whether
    the verdict is decided: a dead marking was found, or ``ss`` is complete."""

    def final_mask(idx: np.ndarray) -> np.ndarray:
        if not a.model.finals or not idx.size:
            return np.zeros(idx.size, dtype=bool)
        out: np.ndarray = final_rows(ss.rows(idx))
        return out

    dead = ss.dead
    stuck = ss.stuck
    dead_bad = dead[~final_mask(dead)] if dead.size else dead
    stuck_bad = stuck[~final_mask(stuck)] if stuck.size else stuck
    n_final_dead = int(dead.size - dead_bad.size)
    if ss.hit is not None:
        dead_bad = np.append(dead_bad, ss.hit)
    n_dead = int(dead.size) + (ss.hit is not None)
    dl_extra = {"dead_markings": n_dead, "final_dead_markings": n_final_dead}
    if dead_bad.size:
        i = int(dead_bad.min())
        deadlock = _counterexample(
            a,
            ss.path(i),
            "a dead marking is reachable",
            marking=net.marking_text(ss.marking(i)),
            **dl_extra,
        )
        return deadlock, True
    if stuck_bad.size:
        i = int(stuck_bad.min())
        deadlock = Verdict(
            UNKNOWN,
            _steps(a, ss.path(i)),
            "the net may wait forever on the host (only guarded transitions or host moves "
            f"enabled) in {net.marking_text(ss.marking(i))}",
            {"witness_steps": _step_info(a, ss.path(i)), **dl_extra},
        )
        return deadlock, ss.complete
    if ss.complete:
        return Verdict(HOLDS, None, None, dl_extra), True
    return Verdict(UNKNOWN, None, ss.reason or "exploration incomplete", dl_extra), False


def observed_places(net: Net) -> frozenset[int]:
    """The places that the model's properties and final markings read."""
    out: set[int] = set()
    for prop in net.properties:
        if prop.predicate is not None:
            out |= places_of(prop.predicate)
    for f in net.finals:
        out |= places_of(f.predicate)
    return frozenset(out)


def _quasi_holds(a: Abstraction) -> Verdict:
    if a.exact:
        return Verdict(HOLDS)
    return Verdict(UNKNOWN, None, "every transition fires in the abstraction only")


__all__ = [
    "HOLDS",
    "UNKNOWN",
    "VIOLATED",
    "Options",
    "Report",
    "StepKind",
    "UnknownStep",
    "Verdict",
    "replay",
    "verify",
]
