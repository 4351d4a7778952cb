"""The query engine: reachability, CTL, LTL and upper-bound queries on a net.

:func:`check_queries` answers a list of :class:`~pnl.temporal.Query` on a model
:class:`~pnl.ir.Net` and returns one :class:`QueryResult` each.  It works on the untimed
abstraction the verifier explores (:mod:`pnl.compiler.analysis.abstraction`):

* ``E F p`` / ``A G p`` with ``p`` a state formula (:func:`pnl.temporal.reachability`) and
  upper bounds are *goals* (:mod:`pnl.compiler.analysis.reach`) decided on the fly: one
  breadth-first
  exploration for all of them, stopped as soon as every goal is decided; a reachability
  witness is a shortest firing sequence.  An upper bound starts from the structural bound
  of the P-semiflows (:mod:`pnl.compiler.analysis.upper`) and stops exploring once a marking attains
  it; otherwise the answer is the maximum over the complete state space.
* with ``QueryOptions.reduction`` (the default) the ``E F``/``A G`` goals that the plain
  search leaves open past its budget are searched on the space reduced by
  reachability-preserving stubborn sets (:mod:`pnl.compiler.analysis.stubborn_reach`, technique
  ``STUBBORN_SETS``); on exact nets each open query is first asked of the net the structural
  reductions keep for it; ``E F deadlock`` goes to :mod:`pnl.compiler.analysis.deadlock_search`;
* the goals that the first ``QueryOptions.state_equation_after`` markings leave open go to
  the state equation (:mod:`pnl.compiler.analysis.state_equation`, see :func:`state_equation_pass`)
  before the exploration goes on: it may prove a target unreachable (technique
  ``STATE_EQUATION``: ``E F`` violated, ``A G`` holds) and lower an upper bound's ceiling;
  it only ever proves unreachability, so ``feasible`` just leaves the goal to the
  exploration.
* other CTL formulas are evaluated by fixpoints over the complete reachability graph
  (:mod:`pnl.compiler.analysis.ctl`), at the initial marking;
* LTL formulas go to the LTL engine (:mod:`pnl.compiler.analysis.ltl`: Büchi automaton of the
  negation, product with the complete graph, emptiness), the propositions evaluated here.

Every ``holds``/``violated`` answer is exact for PNML nets and untimed nets without host
places (the abstraction is then the net itself).  Otherwise (timing, guards, priorities, host
places) the abstraction over-approximates the runs: an answer is kept only when it carries
over (see :func:`preservation` and ``docs/verify.md``), else it is ``unknown`` with the reason
and, when there is one, the abstract witness as a candidate.  A budget that runs out gives
``unknown`` with the reason, never a guess.

>>> from pnl.build import NetBuilder
>>> from pnl.ir import Compare
>>> from pnl.temporal import Atom, Exists, Finally, Query
>>> b = NetBuilder("n"); _ = b.place("A", 2); _ = b.place("B")
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1})
>>> q = Query("q1", Exists(Finally(Atom(Compare(((1, 1),), "==", 2)))), "ctl")
>>> r = check_queries(b.build(), [q, Query("ub", None, "bound", (1,))])
>>> r[0].status, r[0].witness, r[0].mcc_line()
('holds', ['T', 'T'], 'FORMULA q1 TRUE TECHNIQUES EXPLICIT ON_THE_FLY')
>>> r[1].status, r[1].value, r[1].mcc_line()
('holds', 2, 'FORMULA ub 2 TECHNIQUES EXPLICIT STRUCTURAL_BOUNDS')
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from pnl.compiler.analysis.abstraction import Abstraction, StepKind, abstract
from pnl.compiler.analysis.atoms import AtomContext, BoolArray, Cache
from pnl.compiler.analysis.buchi import propositions
from pnl.compiler.analysis.ctl import CTLChecker, Graph, NotCTL
from pnl.compiler.analysis.deadlock_search import find_deadlock
from pnl.compiler.analysis.invariant_proof import prove_unreachable
from pnl.compiler.analysis.invariants import Invariants, p_semiflows
from pnl.compiler.analysis.ltl import Lasso, Limits, check_ltl
from pnl.compiler.analysis.predicates import places_of
from pnl.compiler.analysis.reach import Goal, MaxGoal, ReachGoal, search
from pnl.compiler.analysis.reduce import reduce_for_query
from pnl.compiler.analysis.state_equation import FEASIBLE, INFEASIBLE, max_tokens, may_reach
from pnl.compiler.analysis.statespace import (
    Budget,
    CompiledNet,
    IntArray,
    Progress,
    StateSpace,
    compile_net,
)
from pnl.compiler.analysis.statespace import explore as explore_space
from pnl.compiler.analysis.stubborn_ltl import check_ltl_reduced, without_next
from pnl.compiler.analysis.stubborn_reach import search_reduced
from pnl.compiler.analysis.upper import structural_sum_bound
from pnl.firing import replay
from pnl.ir import Net
from pnl.temporal import (
    All,
    And,
    Atom,
    Const,
    Deadlock,
    Exists,
    Finally,
    Fireable,
    Formula,
    Globally,
    Not,
    Or,
    Query,
    formula_text,
    is_ctl,
    is_ltl,
    is_state_formula,
    negate,
    reachability,
    walk,
)

HOLDS, VIOLATED, UNKNOWN = "holds", "violated", "unknown"


@dataclass(frozen=True)
class QueryOptions:
    """Budgets and semantics of one :func:`check_queries` call.

    CTL paths are maximal: they end in a deadlock or are infinite (the Model Checking
    Contest's semantics, see ``docs/verify.md``); ``deadlock_loops`` instead gives every
    deadlock a self-loop (``E X p`` is then ``p`` in a deadlock, not false).
    """

    max_states: int = 3_000_000
    timeout: float | None = None
    untimed: bool = False
    max_stored_edges: int = 60_000_000  # CTL and LTL need them all
    max_bytes: int | None = 4_000_000_000
    invariant_timeout: float = 2.0
    deadlock_loops: bool = False
    # the state equation (pnl.compiler.analysis.state_equation): it may prove an E F / A G target
    # unreachable and tighten upper bounds; seconds per formula
    state_equation: bool = True
    state_equation_timeout: float = 1.0
    # when the equation has a solution on a net with inhibitor arcs or capacities: refine it
    # with inductive invariants (pnl.compiler.analysis.invariant_proof), seconds per
    # formula (0: off)
    invariant_refinement: float = 3.0
    # markings explored before the LP is tried (0: the LP first); what so small an
    # exploration decides, or a state space that small, needs no LP
    state_equation_after: int = 20_000
    # EF deadlock / AG not deadlock on the stubborn-set reduced space
    # (pnl.compiler.analysis.stubborn)
    # when no query needs the complete graph; E F / A G on the reachability-preserving one
    reduction: bool = True
    # with `reduction`, on exact nets: each E F / A G / upper-bound query on the net the
    # structural reductions keep for it (pnl.compiler.analysis.reduce.reduce_for_query), when that
    # removes at least `structural_gain` of the places and transitions
    structural: bool = True
    structural_gain: float = 0.1


@dataclass
class QueryStats:
    """What a :func:`check_queries` call explored: markings stored over all its
    explorations, and the reductions it used (``stubborn-reach``, ``stubborn-deadlock``,
    ``structural-deadlock``, ``state-equation``)."""

    stored: int = 0
    applied: list[str] = field(default_factory=list)

    def add(self, n: int, *applied: str) -> None:
        self.stored += n
        for a in applied:
            if a not in self.applied:
                self.applied.append(a)


@dataclass
class QueryResult:
    """The answer to one query.

    ``status`` is ``holds``/``violated``/``unknown`` (for an upper bound: ``holds`` when
    ``value`` is the exact maximum).  ``witness`` lists abstract step names (replayable with
    ``pnlc verify --replay``): a firing sequence, or a lasso whose cycle starts after
    ``loop`` steps.  ``techniques`` are the MCC's ``TECHNIQUES`` words.
    """

    id: str
    formula: str
    logic: str
    status: str
    value: int | None = None
    witness: list[str] | None = None
    reason: str | None = None
    techniques: tuple[str, ...] = ()
    loop: int | None = None
    witness_steps: list[dict[str, str]] | None = None
    end: tuple[int, ...] | None = None  # the marking it ends in (of the explored net)

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "id": self.id,
            "formula": self.formula,
            "logic": self.logic,
            "status": self.status,
            "value": self.value,
            "witness": self.witness,
            "reason": self.reason,
        }
        if self.loop is not None:
            out["loop"] = self.loop
        if self.witness_steps is not None:
            out["witness_steps"] = self.witness_steps
        out["techniques"] = list(self.techniques)
        return out

    def mcc_line(self) -> str:
        """``FORMULA <id> TRUE|FALSE|<value> TECHNIQUES ...`` or ``... CANNOT_COMPUTE``."""
        if self.logic == "bound":
            ans = str(self.value) if self.status == HOLDS and self.value is not None else None
        else:
            ans = {HOLDS: "TRUE", VIOLATED: "FALSE"}.get(self.status)
        if ans is None:
            return f"FORMULA {self.id} CANNOT_COMPUTE"
        return f"FORMULA {self.id} {ans} TECHNIQUES " + " ".join(self.techniques)


@dataclass
class Prepared:
    """A model ready for queries: its abstraction, P-semiflows and compiled net."""

    abstraction: Abstraction
    invariants: Invariants
    compiled: CompiledNet
    atoms: AtomContext

    @property
    def exact(self) -> bool:
        return bool(self.abstraction.exact)


def prepare(net: Net, untimed: bool = False, invariant_timeout: float = 2.0) -> Prepared:
    """Abstract and compile ``net`` (P-semiflows size the packed markings)."""
    a = abstract(net, untimed=untimed)
    move = [a.is_net_move(t) for t in range(len(a.net.transitions))]
    sure = [move[t] and t not in a.guarded for t in range(len(move))]
    inv = p_semiflows(a.net, invariant_timeout)
    sb = inv.structural_bounds(a.net)
    cn = compile_net(a.net, a.uncapped, move, sure, [sb.get(p) for p in range(len(a.net.places))])
    return Prepared(a, inv, cn, AtomContext(cn, starts_of(a)))


def starts_of(a: Abstraction) -> dict[int, list[int]]:
    """Model transition -> the abstract transitions that fire or start it."""
    out: dict[int, list[int]] = {}
    for t, kind in enumerate(a.kinds):
        if kind in (StepKind.FIRE, StepKind.START):
            out.setdefault(a.source[t], []).append(t)
    return out


def step_names(a: Abstraction, ts: Sequence[int]) -> list[str]:
    return [a.net.transitions[t].name for t in ts]


def step_info(a: Abstraction, ts: Sequence[int]) -> list[dict[str, str]]:
    out = []
    for t in ts:
        tr = a.net.transitions[t]
        info = {"step": tr.name}
        if tr.origin.line > 0:
            info["origin"] = str(tr.origin)
        out.append(info)
    return out


# ---------------------------------------------------------------- what carries over


def _faithful_atoms(f: Formula, host_in: set[int]) -> bool:
    """Only marking atoms, none reading a place the host fills."""
    for g in walk(f):
        if isinstance(g, Atom) and places_of(g.pred) & host_in:
            return False
        if not isinstance(g, Atom | Const) and is_state_formula(g) and not _connective(g):
            return False  # fireable / deadlock: enabledness differs in the abstraction
    return True


def _connective(g: Formula) -> bool:
    return isinstance(g, Not | And | Or)


def _universal_safety(f: Formula, positive: bool) -> bool:
    """Every quantifier is ``A G`` under an even number of negations, ``E F`` under an odd
    one (so the formula is a nesting of invariants, in ACTL)."""
    if is_state_formula(f):
        return True
    if isinstance(f, Not):
        return _universal_safety(f.item, not positive)
    if isinstance(f, And | Or):
        return all(_universal_safety(g, positive) for g in f.items)
    if positive and isinstance(f, All) and isinstance(f.path, Globally):
        return _universal_safety(f.path.item, positive)
    if not positive and isinstance(f, Exists) and isinstance(f.path, Finally):
        return _universal_safety(f.path.item, positive)
    return False


def preservation(f: Formula, a: Abstraction) -> str | None:
    """How an answer on the abstraction carries over to the model.

    ``"exact"``: the abstraction is exact (or ``f`` is a marking formula, read in the initial
    marking), every answer carries over.  ``"universal"``: ``f``
    is a nesting of invariants (``A G``, ``not E F``) over marking atoms, so *holds* carries
    over (every marking the model reaches, the abstraction reaches); a violation is only a
    candidate.  ``"existential"``: ``not f`` is such a formula, so *violated* carries over.
    ``None``: nothing carries over (``X``, ``U``, ``F`` under ``A`` ..., ``fireable``,
    ``deadlock``, or atoms on places the host fills).
    """
    if a.exact:
        return "exact"
    host_in = {p for p in a.host_places if a.model.places[p].host.value == "in"}
    if not _faithful_atoms(f, host_in):
        return None
    if is_state_formula(f):  # read in the initial marking, the same in both
        return "exact"
    if _universal_safety(f, True):
        return "universal"
    if _universal_safety(f, False):
        return "existential"
    return None


# ---------------------------------------------------------------- the engine


@dataclass
class _Item:
    query: Query
    kind: str  # "reach" | "ctl" | "ltl" | "bound" | "bad"
    text: str
    goal: Goal | None = None
    positive: bool = True  # reach: E F target (True) or A G not target (False)
    result: QueryResult | None = None
    bound_by: str = "STRUCTURAL_BOUNDS"  # bound: where the goal's ceiling comes from


def check_queries(
    net: Net,
    queries: Sequence[Query],
    options: QueryOptions = QueryOptions(),
    progress: Progress | None = None,
    prepared: Prepared | None = None,
    stats: QueryStats | None = None,
) -> list[QueryResult]:
    """Answer ``queries`` on ``net`` (one result each, in order); ``stats``, if given, gets
    what was explored."""
    t0 = time.monotonic()
    stats = stats if stats is not None else QueryStats()

    def left() -> float | None:
        if options.timeout is None:
            return None
        return max(0.01, options.timeout - (time.monotonic() - t0))

    prep = prepared or prepare(net, options.untimed, options.invariant_timeout)
    items = [_classify(prep, q) for q in queries]
    need_graph = any(it.kind in ("ctl", "ltl") for it in items)
    if options.reduction and not need_graph:
        _deadlock_reduced(prep, items, options, left(), progress, stats)
    lp = options.state_equation
    if lp and not need_graph and options.state_equation_after <= 0:
        state_equation_pass(
            prep, items, options.state_equation_timeout, left, options.invariant_refinement
        )
        lp = False
    goals = [it.goal for it in items if it.goal is not None and it.result is None]

    budget = Budget(
        max_states=options.max_states,
        timeout=left(),
        keep_edges=need_graph,
        max_stored_edges=options.max_stored_edges,
        max_bytes=options.max_bytes,
    )
    run = _Run(prep, items, options, left, progress, stats)
    ss: StateSpace | None = None
    if need_graph:
        ss = _graph_space(run, goals, budget, lp)
    elif goals:
        ss = _on_the_fly(run, goals, budget, lp)
    checker = _checker(prep, ss, options) if need_graph and ss is not None else None
    out: list[QueryResult] = []
    for it in items:
        if it.result is None:
            if it.kind == "ltl":
                it.result = _answer_ltl(prep, it, ss, left(), (options, stats))
            elif it.kind == "ctl":
                it.result = _answer_ctl(prep, it, ss, checker)
            else:
                assert ss is not None
                it.result = _answer_goal(prep, it, ss)
        out.append(it.result)
        if "STATE_EQUATION" in it.result.techniques:
            stats.add(0, "state-equation")
    return out


@dataclass
class _Run:
    """What one :func:`check_queries` call's stages share."""

    prep: Prepared
    items: list[_Item]
    options: QueryOptions
    left: Callable[[], float | None]
    progress: Progress | None
    stats: QueryStats


def _graph_space(run: _Run, goals: Sequence[Goal], budget: Budget, lp: bool) -> StateSpace:
    """The complete graph (CTL and LTL need it), its markings fed to the goals; the LP for
    what an incomplete one leaves open."""
    ss = explore_space(run.prep.compiled, budget, run.progress)
    run.stats.add(ss.n_states)
    dead = np.zeros(ss.n_states, dtype=bool)
    dead[ss.dead] = True
    cache: Cache = {}
    for g in goals:
        g.feed(ss.view, 0, dead, cache)
    if lp and not ss.complete:
        state_equation_pass(
            run.prep,
            run.items,
            run.options.state_equation_timeout,
            run.left,
            run.options.invariant_refinement,
        )
    return ss


def _on_the_fly(run: _Run, goals: Sequence[Goal], budget: Budget, lp: bool) -> StateSpace | None:
    """The goals searched on the fly: with the reductions, the reachability goals on the
    stubborn-set reduced space (answered on it here), then the upper bounds (the reduction
    does not keep maxima) on the full one; returns the space the rest is answered on."""
    prep, items = run.prep, run.items
    if run.options.reduction and any(isinstance(g, ReachGoal) for g in goals):
        mine = [it for it in items if isinstance(it.goal, ReachGoal) and it.result is None]
        mine_goals = [it.goal for it in mine if it.goal is not None]
        rs, lp_ran = _goal_search(run, mine_goals, budget, lp, reduced=True)
        on_reduced = rs is not None and "stubborn_sets" in rs.stats
        for it in mine:
            if it.result is None:
                assert rs is not None
                it.result = _answer_goal(prep, it, rs, reduced=on_reduced)
        lp = lp and not lp_ran
        goals = [it.goal for it in items if it.goal is not None and it.result is None]
        budget = replace(budget, timeout=run.left())
    if not goals:
        return None
    ss, _ = _goal_search(run, goals, budget, lp)
    return ss


def needs_graph(prep: Prepared, queries: Sequence[Query]) -> bool:
    """Whether some of ``queries`` needs the complete reachability graph (CTL beyond
    ``E F``/``A G`` of a state formula, LTL); the others are answered on the fly."""
    return any(_classify(prep, q).kind in ("ctl", "ltl") for q in queries)


def _goal_search(
    run: _Run,
    goals: Sequence[Goal],
    budget: Budget,
    lp: bool,
    reduced: bool = False,
) -> tuple[StateSpace | None, bool]:
    """Explore for ``goals`` (on the stubborn-set reduced space if ``reduced``; then they are
    all reachability goals).  With ``lp`` or the structural reductions, a small exploration
    first: what it decides needs neither; the LP then gets the rest, then the structural
    reductions (each open query on the net reduced for it, :func:`_structural_reduced`),
    and the exploration starts again for what they leave open: plain within the budget,
    then, if ``reduced`` and the budget ran out, on the stubborn-set reduced space.  Also
    says whether the LP ran."""
    prep, items, options, left, stats = run.prep, run.items, run.options, run.left, run.stats
    progress = run.progress

    def search_(gs: Sequence[Goal], b: Budget, reduce: bool = reduced) -> StateSpace:
        if reduce:
            ss = search_reduced(prep.compiled, gs, b, progress)
        else:
            ss = search(prep.compiled, gs, b, progress)
        stats.add(ss.n_states, *(("stubborn-reach",) if reduce else ()))
        return ss

    structural = options.reduction and options.structural
    if not (lp or structural or reduced):
        return search_(goals, budget), False
    small = min(options.state_equation_after, options.max_states)
    ss: StateSpace | None = None
    if small > 0:
        # the first look is plain: a space this small costs less than its stubborn sets
        ss = search_(goals, replace(budget, max_states=small), reduce=False)
        if ss.complete or all(g.decided for g in goals):
            return ss, False
        _answer_decided(prep, items, ss)
    if lp:
        state_equation_pass(
            prep, items, options.state_equation_timeout, left, options.invariant_refinement
        )
        if ss is not None:
            _answer_decided(prep, items, ss)  # bounds the LP's ceiling decides
    if structural:
        _structural_reduced(prep, items, options, left, progress, stats)
    rest = [
        g
        for g in goals
        if not g.decided and any(it.goal is g and it.result is None for it in items)
    ]
    if rest and small < options.max_states:
        # the plain search first: within its budget the vector step beats the stubborn
        # sets' per-marking cost (measured: Kanban-5 in 4 s plain, 34 s reduced)
        ss = search_(rest, replace(budget, timeout=left()), reduce=False)
        if ss.complete or not reduced:
            return ss, lp
        _answer_decided(prep, items, ss)
        rest = [g for g in rest if not g.decided]
        remaining = left()
        if remaining is not None and remaining <= 0.01:  # left() never goes below 0.01
            return ss, lp  # no time left for another search
    if rest and reduced:  # past the plain budget: the reduced space may still fit
        ss = search_(rest, replace(budget, timeout=left()))
    return ss, lp  # None: everything was answered without exploring


def _answer_decided(
    prep: Prepared, items: Sequence[_Item], ss: StateSpace, reduced: bool = False
) -> None:
    """Answer the items whose goals ``ss`` (or the LP) decided, before ``ss`` is replaced."""
    for it in items:
        if it.result is None and it.goal is not None and it.goal.decided:
            it.result = _answer_goal(prep, it, ss, reduced)


def _is_deadlock(f: Formula) -> bool:
    return isinstance(f, Deadlock)


def _deadlock_reduced(
    prep: Prepared,
    items: list[_Item],
    options: QueryOptions,
    timeout: float | None,
    progress: Progress | None,
    stats: QueryStats,
) -> None:
    """Answer the ``E F deadlock`` / ``A G not deadlock`` items on the stubborn-set reduced
    space (it holds every reachable dead marking, :mod:`pnl.compiler.analysis.stubborn`) of the
    structurally reduced net where that applies (:mod:`pnl.compiler.analysis.deadlock_search`),
    stopped at the first dead marking; a witness is lifted back to the original net."""
    mine = [
        it
        for it in items
        if it.result is None and isinstance(it.goal, ReachGoal) and _is_deadlock(it.goal.target)
    ]
    if not mine:
        return
    budget = Budget(
        max_states=options.max_states,
        timeout=timeout,
        keep_edges=False,
        max_bytes=options.max_bytes,
    )
    a = prep.abstraction
    found = find_deadlock(
        a.net,
        prep.compiled,
        budget,
        progress,
        structural=options.reduction,
        plain=prep.exact and not a.uncapped,
    )
    stats.add(found.stored, *found.applied)
    tech = ("EXPLICIT", "ON_THE_FLY", "STUBBORN_SETS") + (
        ("STRUCTURAL_REDUCTION",) if "structural-deadlock" in found.applied else ()
    )
    for it in mine:
        it.goal = None
        if found.found:
            status = HOLDS if it.positive else VIOLATED
            what = "" if it.positive else " (a marking violating it is reachable)"
            it.result = _verdict(prep, it, status, found.steps, tech, None, what)
        elif found.complete:
            it.result = _verdict(prep, it, VIOLATED if it.positive else HOLDS, None, tech)
        else:
            it.result = _unknown(it, found.reason or "exploration incomplete")


def _structural_reduced(
    prep: Prepared,
    items: Sequence[_Item],
    options: QueryOptions,
    left: Callable[[], float | None],
    progress: Progress | None,
    stats: QueryStats,
) -> None:
    """Answer the open reachability and upper-bound items of an exact net (no timing, no
    host, no skipped capacity checks) on the net the structural reductions keep for each
    (:func:`pnl.compiler.analysis.reduce.reduce_for_query`), where they remove enough of it; the
    witness is lifted back to a firing sequence of the original net.  An answer the reduced
    net leaves ``unknown`` is left to the search on the original net."""
    a = prep.abstraction
    if not prep.exact or a.uncapped:
        return
    net = a.net
    size = len(net.places) + len(net.transitions)
    sub_options = replace(options, structural=False)
    for it in items:
        if it.result is not None or it.goal is None:
            continue
        if isinstance(it.goal, ReachGoal) and _is_deadlock(it.goal.target):
            continue
        red = reduce_for_query(net, it.query)
        gain = 1 - (len(red.net.places) + len(red.net.transitions)) / max(1, size)
        if not red.rules or gain < options.structural_gain:
            continue
        sub = replace(sub_options, timeout=left())
        (r,) = check_queries(red.net, [red.translate_query(it.query)], sub, progress, None, stats)
        if r.status == UNKNOWN:
            continue
        stats.add(0, "structural-query")
        lifted = None if r.witness is None else red.lift(r.witness)
        it.result = replace(
            r,
            id=it.query.id,
            formula=it.text,
            witness=lifted,
            witness_steps=None if lifted is None else step_info(a, _indices(net, lifted)),
            techniques=(*r.techniques, "STRUCTURAL_REDUCTION"),
            end=None if lifted is None else replay(net, lifted)[-1],
        )
        it.goal = None


def _indices(net: Net, names: Sequence[str]) -> list[int]:
    return [net.transition_index(n) for n in names]


def answer_on_space(
    prep: Prepared,
    ss: StateSpace,
    queries: Sequence[Query],
    options: QueryOptions = QueryOptions(),
) -> list[QueryResult]:
    """Answer ``queries`` on an already explored state space (``ss`` of ``prep.compiled``;
    CTL needs its stored edges).  Used by :func:`pnl.compiler.analysis.verify.verify`.  When ``ss``
    is
    incomplete, the state equation (``options.state_equation``, within ``options.timeout``)
    may still decide the reachability and bound queries the explored markings leave open."""
    items = [_classify(prep, q) for q in queries]
    dead = np.zeros(ss.n_states, dtype=bool)
    dead[ss.dead] = True
    cache: Cache = {}
    for it in items:
        if it.goal is not None:
            it.goal.feed(ss.view, 0, dead, cache)
    if options.state_equation and not ss.complete:
        t0 = time.monotonic()
        end = None if options.timeout is None else t0 + options.timeout

        def left() -> float | None:
            return None if end is None else max(0.0, end - time.monotonic())

        state_equation_pass(
            prep, items, options.state_equation_timeout, left, options.invariant_refinement
        )
    need_graph = any(it.kind == "ctl" for it in items)
    checker = _checker(prep, ss, options) if need_graph else None
    out = []
    for it in items:
        if it.result is None:
            if it.kind == "ctl":
                it.result = _answer_ctl(prep, it, ss, checker)
            elif it.kind == "ltl":
                it.result = _answer_ltl(prep, it, ss, None)
            else:
                it.result = _answer_goal(prep, it, ss)
        out.append(it.result)
    return out


# ---------------------------------------------------------------- the state equation


def lp_place_bounds(a: Abstraction, inv: Invariants) -> list[float]:
    """An upper bound of every place of ``a.net`` that every reachable marking respects, for
    the state equation's big-M constants (``inf``: none known).

    The P-semiflow bound always holds.  A capacity holds when the initial marking respects
    it and every step that skips the capacity check and adds to the place is kept below it
    otherwise: by the place's room (a ``T:finish``) or by an inhibitor arc (``host:fill``).
    """
    net = a.net
    structural = inv.structural_bounds(net)
    rooms = {p for p, _ in a.rooms}
    out: list[float] = []
    for p in net.places:
        b = [float(structural[p.index])] if p.index in structural else []
        if p.capacity is not None and _capacity_holds(a, p.index, p.capacity, rooms):
            b.append(float(p.capacity))
        out.append(min(b, default=float("inf")))
    return out


def _capacity_holds(a: Abstraction, p: int, cap: int, rooms: set[int]) -> bool:
    if a.net.places[p].initial > cap:
        return False
    for t in a.uncapped:
        tr = a.net.transitions[t]
        delta = sum(w for q, w in tr.post if q == p) - sum(w for q, w in tr.pre if q == p)
        if delta <= 0 or p in rooms:
            continue
        below = [w for q, w in tr.inhibit if q == p]  # enabled only when m[p] < w
        if not below or min(below) - 1 + delta > cap:
            return False
    return True


def on_abstraction(f: Formula, starts: Mapping[int, Sequence[int]]) -> Formula:
    """``f`` with every ``fireable`` of model transitions turned into one of the abstract
    transitions that fire or start them (what :class:`AtomContext` evaluates)."""
    if isinstance(f, Fireable):
        return Fireable(tuple(sorted({s for t in f.transitions for s in starts.get(t, ())})))
    if isinstance(f, Not):
        return Not(on_abstraction(f.item, starts))
    if isinstance(f, And | Or):
        return type(f)(tuple(on_abstraction(g, starts) for g in f.items))
    return f


def state_equation_pass(
    prep: Prepared,
    items: Sequence[_Item],
    per_formula: float,
    left: Callable[[], float | None],
    refine: float = 0.0,
) -> None:
    """Decide what the state equation can, before (or instead of) exploring.

    A reachability item whose target no solution of ``m = m0 + C·x`` satisfies is decided
    (``E F`` violated, ``A G`` holds: exactly as a complete exploration that never met the
    target, :func:`_verdict` then applies :func:`preservation`).  A bound item gets the LP
    maximum as its ceiling when it is below the structural one.  ``feasible`` decides
    nothing, unless the equation refined with inductive invariants
    (:func:`~pnl.compiler.analysis.invariant_proof.prove_unreachable`, at most ``refine``
    seconds) has no solution any more.  Each LP runs at most ``per_formula`` seconds (and
    within ``left()``).
    """
    todo = [it for it in items if it.result is None and it.goal is not None and not it.goal.decided]
    if not todo:
        return
    a = prep.abstraction
    bounds = lp_place_bounds(a, prep.invariants)
    init = prep.compiled.initial.reshape(1, -1)
    for it in todo:
        rest = left()
        limit = per_formula if rest is None else min(per_formula, rest / 2)
        if limit < 0.02:
            return
        if isinstance(it.goal, ReachGoal):
            if prep.atoms.evaluate(it.goal.target, init)[0]:
                continue  # met at the initial marking: the exploration decides it at once
            target = on_abstraction(it.goal.target, prep.atoms.starts)
            r = may_reach(a.net, target, uncapped=a.uncapped, bounds=bounds, time_limit=limit)
            refuted = r.status == INFEASIBLE
            how: tuple[str, ...] = ("STATE_EQUATION",)
            if r.status == FEASIBLE and refine > 0:
                seconds = refine if rest is None else min(refine, rest / 2)
                proof = prove_unreachable(
                    a.net,
                    prep.compiled,
                    target,
                    uncapped=a.uncapped,
                    bounds=bounds,
                    time_limit=seconds,
                    flows=prep.invariants.p,
                )
                if proof.proved:
                    refuted = True
                    how = ("STATE_EQUATION", "INDUCTIVE_INVARIANTS")
            if refuted:
                status = VIOLATED if it.positive else HOLDS
                it.result = _verdict(prep, it, status, None, how)
        elif isinstance(it.goal, MaxGoal):
            r = max_tokens(a.net, it.goal.places, bounds=bounds, time_limit=limit)
            old = it.goal.ceiling
            if r.value is not None and (old is None or r.value < old):
                it.goal.tighten(r.value)
                it.bound_by = "STATE_EQUATION"


def _text(prep: Prepared, q: Query) -> str:
    a = prep.abstraction
    if q.formula is None:
        names = a.model.place_names
        return "bound(" + " + ".join(names[p] for p in q.bound or ()) + ")"
    return formula_text(q.formula, a.model.place_names, [t.name for t in a.model.transitions])


def _classify(prep: Prepared, q: Query) -> _Item:
    text = _text(prep, q)
    if q.formula is None:
        places = list(q.bound or ())
        it = _Item(q, "bound", text)
        m0 = prep.compiled.initial.tolist()
        ceiling = structural_sum_bound(prep.invariants.p or [], m0, places)
        it.goal = MaxGoal(places, ceiling)
        return it
    f = q.formula
    if is_state_formula(f):  # decided at the initial marking
        it = _Item(q, "reach", text, positive=True)
        init = prep.compiled.initial.reshape(1, -1)
        holds = bool(prep.atoms.evaluate(f, init)[0])
        status = HOLDS if holds else VIOLATED
        it.result = _verdict(prep, it, status, [] if holds else None, ("INITIAL_STATE",))
        return it
    r = reachability(f)
    if r is not None:
        kind, p = r
        positive = kind == "EF"
        target = p if positive else negate(p)
        return _Item(q, "reach", text, ReachGoal(target, prep.atoms), positive)
    if q.logic == "ltl" or (not is_ctl(f) and is_ltl(f)):
        return _Item(q, "ltl", text)
    if is_ctl(f):
        return _Item(q, "ctl", text)
    it = _Item(q, "bad", text)
    it.result = _unknown(it, "neither a CTL nor an LTL formula")
    return it


def _unknown(it: _Item, reason: str, witness: list[str] | None = None) -> QueryResult:
    return QueryResult(it.query.id, it.text, it.query.logic, UNKNOWN, None, witness, reason)


def _verdict(
    prep: Prepared,
    it: _Item,
    status: str,
    steps: list[int] | None,
    techniques: tuple[str, ...],
    loop: int | None = None,
    what: str = "",
) -> QueryResult:
    """The abstraction's answer ``status`` turned into the model's (see :func:`preservation`)."""
    a = prep.abstraction
    q = it.query
    assert q.formula is not None
    names = step_names(a, steps) if steps is not None else None
    info = step_info(a, steps) if steps is not None else None
    how = preservation(q.formula, a)
    keep = (
        how == "exact"
        or (how == "universal" and status == HOLDS)
        or (how == "existential" and status == VIOLATED)
    )
    if keep:
        return QueryResult(
            q.id, it.text, q.logic, status, None, names, None, techniques, loop, info
        )
    why = "; ".join(a.inexact_reasons)
    host_in = {p for p in a.host_places if a.model.places[p].host.value == "in"}
    if how is None and not _faithful_atoms(q.formula, host_in):
        reason = (
            f"{status} in the untimed abstraction, but the formula reads fireable/deadlock "
            "or a place the host fills (host-dependent), which the abstraction does not "
            f"model exactly ({why})"
        )
    elif how is None:
        reason = (
            f"{status} in the untimed abstraction, which does not carry over to the model "
            f"for this formula ({why})"
        )
    else:
        reason = (
            f"{status} in the untimed abstraction{what}, but the model's {why} may exclude "
            "this run (use --untimed to judge the untimed net)"
        )
    return QueryResult(q.id, it.text, q.logic, UNKNOWN, None, names, reason, techniques, loop, info)


def _answer_goal(prep: Prepared, it: _Item, ss: StateSpace, reduced: bool = False) -> QueryResult:
    q = it.query
    a = prep.abstraction
    if it.kind == "bound":
        assert isinstance(it.goal, MaxGoal)
        g = it.goal
        tech = ("EXPLICIT", it.bound_by) if g.decided else ("EXPLICIT",)
        if not (g.decided or ss.complete) or g.best is None:
            return _unknown(it, ss.reason or "exploration incomplete")
        host_in = {p for p in a.host_places if a.model.places[p].host.value == "in"}
        if not a.exact or host_in & set(g.places):
            reason = (
                f"at most {g.best} in the untimed abstraction; the model's maximum may be "
                "lower: " + "; ".join(a.inexact_reasons)
            )
            return QueryResult(q.id, it.text, q.logic, UNKNOWN, g.best, None, reason, tech)
        return QueryResult(q.id, it.text, q.logic, HOLDS, g.best, None, None, tech)
    assert isinstance(it.goal, ReachGoal)
    g2 = it.goal
    tech2: tuple[str, ...] = ("EXPLICIT", "ON_THE_FLY") + (("STUBBORN_SETS",) if reduced else ())
    if g2.first is not None:
        steps = ss.path(g2.first)
        status = HOLDS if it.positive else VIOLATED
        what = "" if it.positive else " (a marking violating it is reachable)"
        res = _verdict(prep, it, status, steps, tech2, None, what)
        res.end = ss.marking(g2.first)
        return res
    if ss.complete:
        return _verdict(prep, it, VIOLATED if it.positive else HOLDS, None, tech2)
    return _unknown(it, ss.reason or "exploration incomplete")


def _checker(prep: Prepared, ss: StateSpace, options: QueryOptions) -> CTLChecker | None:
    if not ss.complete or ss.edges is None:
        return None
    src, dst, tr = ss.edges
    g = Graph(ss.n_states, src, dst, tr)
    if options.deadlock_loops:
        g = g.with_deadlock_loops()
    dead = np.zeros(ss.n_states, dtype=bool)
    dead[ss.dead] = True
    view = ss.view
    cache: Cache = {}

    def label(f: Formula) -> BoolArray:
        return prep.atoms.evaluate(f, view, dead, cache)

    return CTLChecker(g, label)


def _answer_ctl(
    prep: Prepared, it: _Item, ss: StateSpace | None, checker: CTLChecker | None
) -> QueryResult:
    f = it.query.formula
    assert f is not None
    if checker is None:
        if ss is None or not ss.complete:
            return _unknown(it, (ss.reason if ss else None) or "exploration incomplete")
        return _unknown(
            it,
            f"the reachability graph has {ss.n_edges} edges, more than the stored maximum "
            "(raise --max-edges)",
        )
    try:
        holds = bool(checker.sat(f)[0])
    except NotCTL as e:
        return _unknown(it, str(e))
    wit = checker.witness(f)
    steps: list[int] | None = None
    loop: int | None = None
    if wit is not None:
        edges, loop = wit
        steps = [int(checker.g.tr[e]) for e in edges if checker.g.tr[e] >= 0]
        if loop is not None and all(checker.g.tr[e] < 0 for e in edges[loop:]):
            loop = None  # the cycle is a deadlock's self-loop: a finite maximal path
    status = HOLDS if holds else VIOLATED
    return _verdict(prep, it, status, steps, ("EXPLICIT", "CTL_FIXPOINT"), loop)


def _answer_ltl(
    prep: Prepared,
    it: _Item,
    ss: StateSpace | None,
    timeout: float | None,
    reducing: tuple[QueryOptions, QueryStats] | None = None,
) -> QueryResult:
    """LTL by the automata-theoretic method (:mod:`pnl.compiler.analysis.ltl`) on the complete
    graph; the propositions are evaluated here, so ``fireable`` reads the abstraction's
    starts.  When the graph is incomplete and ``reducing`` (with its options' reduction),
    a formula without ``X`` is checked on the LTL-X stubborn-set graph instead."""
    f = it.query.formula
    assert f is not None
    if ss is None or not ss.complete or ss.edges is None:
        why = (ss.reason if ss is not None else None) or "exploration incomplete"
        if ss is not None and ss.complete:
            why = f"the reachability graph has {ss.n_edges} edges, more than the stored maximum"
        if reducing is not None and reducing[0].reduction and without_next(f):
            got = _ltl_reduced(prep, it, f, timeout, *reducing)
            if got is not None:
                return got
        return _unknown(it, why)
    dead = np.zeros(ss.n_states, dtype=bool)
    dead[ss.dead] = True
    path = f.path if isinstance(f, All | Exists) else f
    cache: Cache = {}
    truth = {p: prep.atoms.evaluate(p, ss.view, dead, cache) for p in propositions(path)}
    r = check_ltl(ss, f, truth, Limits(timeout=timeout))
    if r.status == UNKNOWN:
        return _unknown(it, r.reason or "LTL check gave up")
    steps, loop = _lasso_steps(r.lasso)
    return _verdict(prep, it, r.status, steps, ("EXPLICIT", "LTL_BUCHI"), loop)


def _lasso_steps(lasso: Lasso | None) -> tuple[list[int] | None, int | None]:
    """A lasso as witness steps (stutters left out) and the index where its loop starts."""
    if lasso is None:
        return None, None
    pre = [t for t in lasso.prefix_transitions if t >= 0]
    cyc = [t for t in lasso.cycle_transitions if t >= 0]
    return pre + cyc, (len(pre) if cyc else None)


def _ltl_reduced(
    prep: Prepared,
    it: _Item,
    f: Formula,
    timeout: float | None,
    options: QueryOptions,
    stats: QueryStats,
) -> QueryResult | None:
    """``f`` on the LTL-X reduced graph (:mod:`pnl.compiler.analysis.stubborn_ltl`), within
    ``options.max_states`` markings and ``timeout``; ``None`` past them."""

    def evaluate(p: Formula, rows: IntArray, dead: BoolArray) -> BoolArray:
        return prep.atoms.evaluate(p, rows, dead, {})

    got = check_ltl_reduced(prep.compiled, f, evaluate, options.max_states, timeout)
    if got is None:
        return None
    r, stored = got
    stats.add(stored, "stubborn-ltl")
    if r.status == UNKNOWN:
        return None
    steps, loop = _lasso_steps(r.lasso)
    how = ("EXPLICIT", "LTL_BUCHI", "STUBBORN_SETS")
    return _verdict(prep, it, r.status, steps, how, loop)
