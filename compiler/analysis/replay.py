"""Replaying a witness of ``pnlc verify``: its steps fired with the rule of the untimed
abstraction the verifier explored (:mod:`pnl.compiler.analysis.abstraction`).

Steps are transition names (atomic firing), ``T:start`` / ``T:finish`` for timed
transitions, ``host:fill:P`` / ``host:drain:P`` for host moves.  :func:`replay_abstract`
returns the :class:`pnl.firing.Replay` of :func:`pnl.firing.replay_sequence` on the
abstraction, its markings cut to the model's places; :func:`replay` is the same as the
list of markings, raising at the first step that fails.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("n")
>>> a, c, t = b.place("A", 1), b.place("B"), b.transition("T", pre={"A": 1}, post={"B": 1})
>>> r = replay_abstract(b.build(), ["T", "U"])
>>> r.failed_step, r.reason, r.detail
(2, 'unknown step', "step 2: no such step 'U'")
"""

from __future__ import annotations

from collections.abc import Sequence

from pnl.compiler.analysis.abstraction import abstract
from pnl.firing import Replay, UnknownStep, replay_sequence
from pnl.ir import Marking, Net


def replay_abstract(net: Net, steps: Sequence[str], untimed: bool = False) -> Replay:
    """Fire the abstract ``steps`` from the initial marking (``untimed``: the abstraction of
    ``pnlc verify --untimed``); the markings are those of the model's places."""
    a = abstract(net, untimed=untimed)
    return replay_sequence(a.net, steps, uncapped=a.uncapped, keep=a.n_model_places)


def replay(net: Net, steps: Sequence[str], untimed: bool = False) -> list[Marking]:
    """Check a witness: the markings of the model's places along the abstract ``steps``;
    raises ``ValueError`` at the first step that is not enabled, :class:`UnknownStep` (a
    ``ValueError``) at the first step that names nothing."""
    return replay_abstract(net, steps, untimed).checked()


__all__ = ["Replay", "UnknownStep", "replay", "replay_abstract"]
