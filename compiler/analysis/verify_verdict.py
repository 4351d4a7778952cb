"""The verdicts of ``pnlc verify`` and the typed details they carry.

A :class:`Verdict` is ``holds``, ``violated`` (with a witness) or ``unknown`` (with the
reason); its :attr:`Verdict.detail` holds what the verdict found besides (dead marking
counts, the pump of an unbounded net, the transitions that are not live, ...) as one of
the :class:`Detail` dataclasses below.  :meth:`Verdict.to_json` writes a detail's fields
that are set, in the order the class declares them, after ``status``, ``witness`` and
``reason`` (the JSON object of ``docs/verify.md``).

>>> v = Verdict(HOLDS, detail=DeadlockDetail(dead_markings=2, final_dead_markings=2))
>>> v.to_json()
{'status': 'holds', 'witness': None, 'dead_markings': 2, 'final_dead_markings': 2}
>>> v.detail.dead_markings if isinstance(v.detail, DeadlockDetail) else None
2
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, fields, is_dataclass
from typing import Any

from pnl.compiler.analysis.abstraction import Abstraction
from pnl.compiler.analysis.query import step_names

HOLDS, VIOLATED, UNKNOWN = "holds", "violated", "unknown"

StepInfo = dict[str, str]  # one witness step as the query engine writes it: step, origin


def _json(value: Any) -> Any:
    if isinstance(value, Fields):
        return value.to_json()
    if isinstance(value, dict):
        return {k: _json(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_json(v) for v in value]
    return value


@dataclass(frozen=True)
class Fields:
    """A record written as a JSON object: its fields that are not ``None``, in order
    (tuples as lists)."""

    def to_json(self) -> dict[str, Any]:
        assert is_dataclass(self)
        out: dict[str, Any] = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if value is not None:
                out[f.name] = _json(value)
        return out


@dataclass(frozen=True)
class Detail(Fields):
    """What a verdict carries besides its status, witness and reason."""


@dataclass(frozen=True)
class DeadlockDetail(Detail):
    """Deadlock freedom: the dead markings found (``final_dead_markings`` of them are
    declared final), and the dead or stuck marking of a witness."""

    witness_steps: list[StepInfo] | None = None
    marking: str | None = None
    dead_markings: int = 0
    final_dead_markings: int = 0


@dataclass(frozen=True)
class InvariantProofDetail(Detail):
    """A verdict proved without exploring: the state equation has no solution once these
    inductive invariants (as text, over the abstraction's place names) join it, after
    ``rounds`` refinements (:mod:`pnl.compiler.analysis.invariant_proof`)."""

    invariants: tuple[str, ...]
    rounds: int


@dataclass(frozen=True)
class PumpSteps(Fields):
    """A pump as step names: after ``prefix`` the ``cycle`` can repeat forever, and each
    time it adds to ``places``."""

    prefix: tuple[str, ...]
    cycle: tuple[str, ...]
    places: tuple[str, ...]


@dataclass(frozen=True)
class UnboundedDetail(Detail):
    """Boundedness violated: the pump that witnesses it and the unbounded places."""

    witness_steps: list[StepInfo] | None = None
    pump: PumpSteps | None = None
    unbounded_places: tuple[str, ...] = ()


@dataclass(frozen=True)
class TransitionLiveness(Fields):
    live: bool
    quasi_live: bool


@dataclass(frozen=True)
class LivenessDetail(Detail):
    """Liveness: every transition's facts; when violated, the ``not_live`` transitions and
    the one (``transition``) whose witness leads where it can never fire again."""

    witness_steps: list[StepInfo] | None = None
    transition: str | None = None
    not_live: tuple[str, ...] | None = None
    transitions: dict[str, TransitionLiveness] = field(default_factory=dict)


@dataclass(frozen=True)
class DeadTransitionsDetail(Detail):
    """Quasi-liveness violated: the transitions that never fire."""

    dead_transitions: tuple[str, ...]


@dataclass(frozen=True)
class ReversibilityDetail(Detail):
    """Reversibility: the number of home markings; when violated, the strongly connected
    components of the reachability graph and how many of them are bottom ones."""

    home_markings: int
    components: int | None = None
    bottom_components: int | None = None


@dataclass(frozen=True)
class PropertyDetail(Detail):
    """A declared property: the witness's steps, where its cycle starts (a lasso) and the
    marking it ends in."""

    witness_steps: list[StepInfo] | None = None
    loop: int | None = None
    marking: str | None = None


@dataclass
class Verdict:
    """One answer: ``status`` is :data:`HOLDS`, :data:`VIOLATED` (``witness``: abstract
    step names that :func:`pnl.compiler.analysis.verify.replay` checks) or :data:`UNKNOWN`
    (``reason`` says why)."""

    status: str
    witness: list[str] | None = None
    reason: str | None = None
    detail: Detail | None = None

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {"status": self.status, "witness": self.witness}
        if self.reason is not None:
            out["reason"] = self.reason
        if self.detail is not None:
            out.update(self.detail.to_json())
        return out

    @property
    def extra(self) -> dict[str, Any]:
        """The detail's JSON fields (a fresh dict; the typed fields are :attr:`detail`)."""
        return {} if self.detail is None else self.detail.to_json()


def counterexample(a: Abstraction, ts: Sequence[int], what: str, detail: Detail) -> Verdict:
    """``violated`` on an exact abstraction, else ``unknown`` with the abstract witness
    ``ts`` (``what`` it shows, in the abstraction).

    An empty witness is the initial marking, which is the model's own: ``violated`` too.
    """
    steps = step_names(a, ts)
    if a.exact or not steps:
        return Verdict(VIOLATED, steps, None, detail)
    return Verdict(
        UNKNOWN,
        steps,
        f"{what} in the untimed abstraction, which allows more runs than the model "
        f"({'; '.join(a.inexact_reasons)}): the model may not have this run "
        "(use --untimed to judge the untimed net)",
        detail,
    )
