"""One measured run of a robot net with the virtual robot as its host.

The caller loads the net (this package never imports the front end)::

    net = pnl.load("models/dual_arm/robot3.pnl")
    result = run_robot(net, read_csv("models/dual_arm/components_100.csv"), sd=2)
    result.steps, result.completed, result.collisions      # (2480, True, 0)

The run builds a :class:`~pnl.runtime.robot.host.RobotHost` on the component
file(s), runs the :class:`~pnl.runtime.simulator.Simulator` until the net is
quiescent (the collision manager's clock stops on ``ALL_DONE``) or the time
limit, and reads the measures off the host and its streaming checker.
"""

from __future__ import annotations

import io
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from pnl.fileio import write_text_atomic
from pnl.ir import Net
from pnl.runtime.robot.checker import CheckReport
from pnl.runtime.robot.components import Component
from pnl.runtime.robot.geometry import GEOMETRY, Geometry
from pnl.runtime.robot.host import DataFile, RobotError, RobotHost
from pnl.runtime.simulator import Simulator
from pnl.runtime.trace import JsonlTrace, MemoryTrace, TraceSink

DONE_PLACE = "ALL_DONE"


@dataclass
class RobotResult:
    """The outcome of :func:`run_robot`.

    ``steps`` is the paper's measure: time units until the last component of
    the last PCB is placed.  ``completed``: every component placed on every PCB
    and the net reached ``ALL_DONE`` before the time limit.
    """

    steps: int
    completed: bool
    collisions: int
    out_of_range: int
    swept: int  # continuous-time overlaps between recorded states (see the checker)
    placed: int
    components: int
    end_time: int
    reason: str
    firings: int
    check: CheckReport = field(repr=False)
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def succeeded(self) -> bool:
        """Completed, without a collision and without leaving the workspace."""
        return self.completed and self.collisions == 0 and self.out_of_range == 0

    def measures(self) -> dict[str, Any]:
        """The measures as ``pnlc robot --json`` prints them (after the run's inputs)."""
        return {
            "steps": self.steps,
            "completed": self.completed,
            "collisions": self.collisions,
            "out_of_range": self.out_of_range,
            "swept_collisions": self.swept,
            "placed": self.placed,
            "end_time": self.end_time,
            "stop": self.reason,
            "firings": self.firings,
            **self.extra,
        }


def has_collision_manager(net: Net) -> bool:
    """Whether ``net`` asks the host's ``no_collision`` guard, so that a run needs a
    safety distance (Robots 3 and 4); the others take none."""
    return any(t.guard is not None and t.guard.name == "no_collision" for t in net.transitions)


def per_arm_eof(arms: Sequence[int] = (1, 2)) -> dict[int, str]:
    return {a: f"END_OF_FILE_{a}" for a in arms}


def run_robot(
    net: Net,
    components: Sequence[Component] | Mapping[int, Sequence[Component]],
    sd: int | None = None,
    pcbs: int = 1,
    trace: str | Path | IO[str] | None = None,
    limit: int | None = None,
    cap_x_margin: bool = True,
    geometry: Geometry = GEOMETRY,
    net_trace: TraceSink | None = None,
    retreat: int = 0,
) -> RobotResult:
    """Run ``net`` (a robot of ``models/dual_arm/``) on a component list.

    ``components``: one list shared by both arms (one file pointer, EOF in
    ``END_OF_FILE``), or a mapping ``{1: list, 2: list}`` of per-arm files
    (EOF in ``END_OF_FILE_1`` / ``END_OF_FILE_2``, Robot 4).  ``limit``: the
    time limit (default generous: 2000 + 400 per component); a run still going
    then is reported ``completed=False``, never silently cut.  ``net_trace``: a sink for
    the net's own trace (``docs/runtime.md``, section 4), e.g. a
    :class:`~pnl.runtime.JsonlTrace` for ``pnlc animate``.  ``retreat``: see
    :class:`~pnl.runtime.robot.host.RobotHost`.
    """
    if isinstance(components, Mapping):
        files = {a: DataFile(list(components[a]), f"END_OF_FILE_{a}") for a in (1, 2)}
        total = sum(len(components[a]) for a in (1, 2))
    else:
        shared = DataFile(list(components), "END_OF_FILE")
        files = {1: shared, 2: shared}
        total = len(components)
    for f in files.values():
        if f.eof_place not in net.place_names:
            raise RobotError(f"the net {net.name} has no place {f.eof_place} for this file")
    if DONE_PLACE not in net.place_names:
        raise RobotError(f"the net {net.name} has no place {DONE_PLACE}")
    if limit is None:
        limit = 2000 + 400 * total * pcbs
    own: IO[str] | None = None
    sink: IO[str] | None
    if isinstance(trace, (str, Path)):
        own = sink = open(trace, "w", encoding="utf-8")  # noqa: SIM115
    else:
        sink = trace
    try:
        host = RobotHost(files, sd, geometry, pcbs, sink, cap_x_margin, retreat=retreat)
        sim = Simulator(net, host=host, trace=net_trace)
        result = sim.run(until=limit)
    finally:
        if own is not None:
            own.close()
    done = sim.tokens(DONE_PLACE) >= 1
    completed = done and host.placed == total * pcbs
    check = host.checker.report
    return RobotResult(
        steps=host.last_placement_end if completed else sim.now,
        completed=completed,
        collisions=check.collisions,
        out_of_range=check.out_of_range,
        swept=check.swept,
        placed=host.placed,
        components=total * pcbs,
        end_time=sim.now,
        reason=result.reason,
        firings=result.total_firings,
        check=check,
        extra=host.summary(),
    )


@dataclass
class Recorded:
    """A run of :func:`run_recorded`: its result and, when recorded, the net's trace
    (``records``, header first) and the arms' positions (``positions``, JSON Lines)."""

    result: RobotResult
    records: list[dict[str, Any]] | None = None
    positions: str | None = None


class _Tee:
    """A trace sink writing to two sinks."""

    def __init__(self, a: TraceSink, b: TraceSink) -> None:
        self.a, self.b = a, b

    def write(self, record: dict[str, Any]) -> None:
        self.a.write(record)
        self.b.write(record)

    def close(self) -> None:
        pass


def run_recorded(
    net: Net,
    components: Sequence[Component] | Mapping[int, Sequence[Component]],
    sd: int | None = None,
    pcbs: int = 1,
    *,
    trace: str | None = None,
    net_trace: str | None = None,
    record: bool = False,
    limit: int | None = None,
    cap_x_margin: bool = True,
    geometry: Geometry = GEOMETRY,
    retreat: int = 0,
) -> Recorded:
    """:func:`run_robot` with its traces: the arms' positions to the file ``trace``, the
    net's own trace to the file ``net_trace`` (committed only when the run ends, removed
    when it raises), and with ``record`` both kept in memory as well (for the page of the
    run; ``trace`` is then written once the run has ended).  Raises ``OSError`` for a
    trace that cannot be written and :class:`~pnl.runtime.errors.HostError` for a run
    the host stops."""
    memory = MemoryTrace() if record else None
    positions = io.StringIO() if record else None
    sink: JsonlTrace | None = None
    try:
        sink = JsonlTrace(net_trace) if net_trace else None
        both: TraceSink | None = sink or memory
        if sink is not None and memory is not None:
            both = _Tee(sink, memory)
        res = run_robot(
            net,
            components,
            sd,
            pcbs,
            positions if positions is not None else trace,
            limit,
            cap_x_margin=cap_x_margin,
            geometry=geometry,
            net_trace=both,
            retreat=retreat,
        )
        if positions is not None and trace:
            write_text_atomic(trace, positions.getvalue())
    except BaseException:
        if sink is not None:
            sink.abort()
        raise
    if sink is not None:
        sink.close()
    if memory is None or positions is None:
        return Recorded(res)
    return Recorded(res, memory.records, positions.getvalue())
