"""The host binding API: the program beside the net (the paper's "computer").

A host fills ``host in`` places (:meth:`Simulator.inject`), drains ``host out``
places (:meth:`Simulator.take`), answers the model's named guards and
performs its named actions.  Subclass :class:`Host` and override what the
model uses; the defaults raise a :class:`HostError` naming the unknown guard
or action.

See ``docs/runtime.md`` (section 5) for a complete example.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pnl.ir import HostRole, Net, Transition
from pnl.runtime.errors import HostError
from pnl.span import Span

if TYPE_CHECKING:
    from pnl.ir import HostCall
    from pnl.runtime.simulator import Simulator


class Host:
    """Base class of host programs; every hook has a safe default except guard/action."""

    sim: Simulator | None = None

    def attach(self, sim: Simulator) -> None:
        """Called once by the :class:`Simulator` constructor, before any run."""
        self.sim = sim

    def guard(self, call: HostCall, transition: Transition) -> bool:
        """Answer the guard ``call`` of ``transition``.  Must be pure: no inject/take here."""
        raise HostError(
            f"the host does not implement the guard {call} of transition {transition.name}",
            transition.origin,
        )

    def action(self, call: HostCall, transition: Transition) -> None:
        """Perform the action ``call`` of ``transition`` (called at its start, after the
        input tokens are consumed).  May :meth:`Simulator.inject` / :meth:`Simulator.take`."""
        raise HostError(
            f"the host does not implement the action {call} of transition {transition.name}",
            transition.origin,
        )

    def on_instant(self, now: int) -> None:
        """Called after each instant's selection loop has quiesced.  May inject/take (the
        selection loop then runs again in the same instant) or ask for a later wake-up."""


def host_connections(net: Net) -> list[tuple[Span, str]]:
    """Every host connection of ``net`` (host places, guards, actions), in source order.

    Each item is ``(span, description)``; elements without a source position
    (built in Python) keep their index order after the located ones.
    """
    found: list[tuple[int, tuple[str, int, int], Span, str]] = []
    for p in net.places:
        if p.host is not HostRole.NONE:
            found.append(
                (len(found), _key(p.origin), p.origin, f"place {p.name} is 'host {p.host.value}'")
            )
    for t in net.transitions:
        if t.guard is not None:
            found.append(
                (len(found), _key(t.origin), t.origin, f"transition {t.name} has guard {t.guard}")
            )
        if t.action is not None:
            found.append(
                (len(found), _key(t.origin), t.origin, f"transition {t.name} has action {t.action}")
            )
    found.sort(key=lambda item: (item[1], item[0]))
    return [(span, text) for _, _, span, text in found]


def _key(span: Span) -> tuple[str, int, int]:
    if span.line < 1:
        return ("\uffff", 0, 0)  # unlocated: after every located element
    return (span.file, span.line, span.col)
