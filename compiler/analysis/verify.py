"""``pnlc verify``: every analysis of a net, with honest verdicts.

:func:`verify` takes a model :class:`~pnl.ir.Net` and returns a :class:`Report`: the state
space of its untimed abstraction (:mod:`pnl.compiler.analysis.abstraction`), boundedness (exact
bounds, or an unboundedness proof from :mod:`pnl.compiler.analysis.coverability`), deadlocks (with
the shortest firing sequence), liveness and home markings (:mod:`pnl.compiler.analysis.liveness`),
P/T-semiflows (:mod:`pnl.compiler.analysis.invariants`) and every property declared in the model.

Each :class:`Verdict` is ``holds``, ``violated`` (with a witness: abstract step names that
:func:`replay` checks) or ``unknown`` (with the reason).  When the abstraction is not exact
(timing, priorities, guards, host places) a counterexample of the abstraction may not be a run
of the model, so it is reported as ``unknown`` carrying the abstract witness; ``holds`` is
always sound.  ``docs/verify.md`` states the semantics.

The analyses are the passes of :data:`PASSES`, one module each (``verify_proved_bounds``,
``verify_coverability``, ``verify_plan``, ``verify_explore``, ``verify_bounded``,
``verify_liveness``, ``verify_properties``): functions of the shared
:class:`~pnl.compiler.analysis.verify_context.Context` that return a typed result, which the later
passes and :func:`report` read (``docs/architecture.md``).

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n"); _ = b.place("A", 1); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> r = verify(b.build())
>>> r.states, r.deadlock_free.status, r.deadlock_free.witness
(2, 'violated', ['T'])
>>> d = r.deadlock_free.detail
>>> d.marking, d.dead_markings  # a DeadlockDetail
('{B: 1}', 1)
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from pnl.compiler.analysis.abstraction import Abstraction, StepKind
from pnl.compiler.analysis.coverability import Coverability
from pnl.compiler.analysis.invariants import Invariants, semiflow_text
from pnl.compiler.analysis.liveness import Liveness
from pnl.compiler.analysis.replay import UnknownStep, replay
from pnl.compiler.analysis.statespace import Progress, StateSpace
from pnl.compiler.analysis.verify_bounded import Boundedness, boundedness
from pnl.compiler.analysis.verify_context import Context, Options, Pass, prepare
from pnl.compiler.analysis.verify_context import observed_places as observed_places
from pnl.compiler.analysis.verify_coverability import quick_coverability
from pnl.compiler.analysis.verify_explore import Exploration, explore_space
from pnl.compiler.analysis.verify_liveness import LivenessVerdicts, liveness
from pnl.compiler.analysis.verify_plan import NOT_BUILT, Plan, plan
from pnl.compiler.analysis.verify_properties import PropertyVerdicts, properties
from pnl.compiler.analysis.verify_proved_bounds import proved_bounds
from pnl.compiler.analysis.verify_verdict import HOLDS, UNKNOWN, VIOLATED, Verdict
from pnl.exitcodes import Exit
from pnl.ir import Net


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
            "reason": self.space.reason if self.full else NOT_BUILT,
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


# the passes, in order: each reads the context and the results of those before it
PASSES: tuple[Pass, ...] = (
    proved_bounds,  # P-semiflows (in the context) and the state equation
    quick_coverability,  # a pump caps the exploration of an unbounded net
    plan,  # the full space, or each verdict on a reduced space of its own
    explore_space,  # and the deadlock verdict, with the stubborn-set fallback
    boundedness,  # after a longer coverability search, if it may help
    liveness,  # and quasi-liveness, reversibility
    properties,  # the declared properties, through the query engine
)


def verify(net: Net, options: Options = Options(), progress: Progress | None = None) -> Report:
    """Run every analysis on ``net`` within ``options``' budgets: :data:`PASSES` on the
    context of :func:`~pnl.compiler.analysis.verify_context.prepare`."""
    ctx = prepare(net, options, progress)
    for run in PASSES:
        ctx.add(run(ctx))
    return report(ctx)


def report(ctx: Context) -> Report:
    """The report of the passes' results in ``ctx``."""
    ex = ctx.get(Exploration)
    bd = ctx.get(Boundedness)
    lv = ctx.get(LivenessVerdicts)
    props = ctx.get(PropertyVerdicts)
    p = ctx.get(Plan)
    return Report(
        model=ctx.net,
        abstraction=ctx.abstraction,
        space=ex.space,
        invariants=ctx.invariants,
        coverability=bd.coverability,
        liveness=lv.analysis,
        bounded=bd.verdict,
        deadlock_free=ex.deadlock,
        live=lv.live,
        quasi_live=lv.quasi_live,
        reversible=lv.reversible,
        properties=props.verdicts,
        bounds=bd.bounds,
        upper_bounds=bd.upper,
        seconds=time.monotonic() - ctx.started,
        reduced=ex.reduced,
        applied=(*ex.applied, *(x for x in props.applied if x not in ex.applied)),
        full=p.full,
        deadlock_only=p.deadlock_only,
        safety_only=p.safety,
        stored_elsewhere=props.stored,
    )


__all__ = [
    "HOLDS",
    "PASSES",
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
