"""Errors of the runtime.  All derive from :class:`SimulationError`.

An error may carry the :class:`~pnl.span.Span` of the model element it is
about (a transition's ``origin``), so the CLI can print it as a
``file:line:col: error: message`` diagnostic.
"""

from __future__ import annotations

from pnl.span import NO_SPAN, Span


class SimulationError(Exception):
    """A run cannot go on (or cannot start); ``span`` points at the model element."""

    def __init__(self, message: str, span: Span = NO_SPAN) -> None:
        super().__init__(message)
        self.message = message
        self.span = span


class ZenoError(SimulationError):
    """More than ``max_firings_per_instant`` starts in one instant (a zero-time loop).

    ``detail`` is the message without the advice on raising the limit (the CLI
    gives its own advice, in terms of its options).
    """

    def __init__(self, detail: str, span: Span = NO_SPAN, advice: str = "") -> None:
        super().__init__(detail + (f"; {advice}" if advice else ""), span)
        self.detail = detail


class HostError(SimulationError):
    """A host connection is missing or misused (unknown guard/action, inject into a non-input)."""


class CapacityError(HostError):
    """An ``inject`` would take a place beyond its capacity (counting tokens in flight)."""


class ReentrancyError(SimulationError):
    """A host hook called ``run`` or ``step`` of the simulator it is attached to."""
