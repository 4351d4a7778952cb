"""The workspace of a robot run, step by step, for the page of ``pnlc robot --html``.

:func:`workspace` turns a run — its component file(s), the net's trace records and the
position trace of the host (``docs/robot.md``, section 8) — into plain data the page
draws beside the net: the geometry in pixels, the safety distance, the arms' positions
per time step and the state of every component after every net event.  The component
states follow the host's actions as the net trace records them (an action runs when its
transition starts): ``read_record(arm)`` assigns the next record of the arm's file,
``pick_component(arm)`` puts it into the arm's gripper, ``place_component(arm)`` places
it, ``feed_pcb`` brings a new, empty board, ``reset_file_pointer`` rewinds the file(s).  The
count of placed components so derived is checked against the host's own ``placed`` at
every time step; a difference is a :class:`ValueError`, never a silent picture.

Component states: 0 pending, 1 assigned to arm 1, 2 to arm 2, 3 in arm 1's gripper,
4 in arm 2's gripper, 5 placed.
"""

from __future__ import annotations

from bisect import bisect_right
from collections.abc import Mapping, Sequence
from typing import Any

from pnl.ir import HostCall, Net
from pnl.runtime.robot.components import Component
from pnl.runtime.robot.geometry import GEOMETRY, STEP_PX, Geometry

PENDING, ASSIGNED, HELD, PLACED = 0, 1, 3, 5


def _files(
    components: Sequence[Component] | Mapping[int, Sequence[Component]],
) -> tuple[list[Component], dict[int, tuple[int, int]]]:
    """All components in one list, and per arm its file as a (start, end) slice."""
    if isinstance(components, Mapping):
        one, two = list(components[1]), list(components[2])
        return one + two, {1: (0, len(one)), 2: (len(one), len(one) + len(two))}
    every = list(components)
    return every, {1: (0, len(every)), 2: (0, len(every))}


class _Components:
    """The component states as the host's actions change them (the module docstring)."""

    def __init__(self, files: dict[int, tuple[int, int]], count: int) -> None:
        self.files = files
        self.shared = files[1] == files[2]
        self.pointer = {1: files[1][0], 2: files[2][0]}
        self.state = [PENDING] * count
        self.job: dict[int, int | None] = {1: None, 2: None}
        self.placed = 0

    def changes(self, call: HostCall) -> list[tuple[int, int]]:
        """The (component, new state) pairs of the action ``call``; updates the file
        pointers, the arms' jobs and the count of placements (not ``state``)."""
        arm = int(call.args[0]) if call.args else 0
        if call.name == "read_record":
            return [(self._next(arm), ASSIGNED - 1 + arm)]
        if call.name in ("pick_component", "place_component"):
            job = self.job[arm]
            if job is None:
                return []
            if call.name == "pick_component":
                return [(job, HELD - 1 + arm)]
            self.job[arm] = None
            self.placed += 1
            return [(job, PLACED)]
        if call.name == "feed_pcb":  # a new board: the last one stays shown until then
            return [(c, PENDING) for c, s in enumerate(self.state) if s == PLACED]
        if call.name == "reset_file_pointer":
            self.pointer = {1: self.files[1][0], 2: self.files[2][0]}
        return []

    def _next(self, arm: int) -> int:
        """Assign the next record of ``arm``'s file (the shared file: one pointer)."""
        c = self.pointer[1 if self.shared else arm]
        self.pointer[1 if self.shared else arm] = c + 1
        if self.shared:
            self.pointer[2] = self.pointer[1]
        self.job[arm] = c
        return c


def workspace(
    net: Net,
    components: Sequence[Component] | Mapping[int, Sequence[Component]],
    net_records: Sequence[dict[str, Any]],
    positions: Sequence[dict[str, Any]],
    sd: int | None,
    every: int,
    g: Geometry = GEOMETRY,
) -> dict[str, Any]:
    """The page's ``robot`` data (see the module docstring); ``every`` must be the
    timeline's snapshot interval.  Pixels throughout (one step = 10 px)."""
    comps, files = _files(components)
    fold = _Components(files, len(comps))
    actions = {t.name: t.action for t in net.transitions if t.action is not None}
    deltas: list[int] = []
    offsets = [0]
    snaps = [list(fold.state)]
    placed_at: list[tuple[int, int]] = []  # (time, placed so far) after each event
    for i, rec in enumerate(net_records[1:], start=1):
        call = actions.get(rec.get("transition", "")) if rec["event"] in ("start", "fire") else None
        for c, s in fold.changes(call) if call is not None else ():
            fold.state[c] = s
            deltas += (c, s)
        offsets.append(len(deltas))
        placed_at.append((int(rec["time"]), fold.placed))
        if i % every == 0:
            snaps.append(list(fold.state))
    _check_placed(placed_at, positions)
    return {
        **_geometry(g, sd),
        "components": [[c.x, c.y] for c in comps],
        **_arms(positions, g),
        "cd": deltas,
        "cdo": offsets,
        "csnaps": snaps,
    }


def _geometry(g: Geometry, sd: int | None) -> dict[str, Any]:
    """The workspace's fixed parts and the safety distance, in pixels."""
    return {
        "width": g.width * STEP_PX,
        "height": g.height * STEP_PX,
        "shared": [g.shared_left * STEP_PX, g.shared_right * STEP_PX],
        "thickness": g.thickness * STEP_PX,
        "pcb": [
            g.pcb_x[0] * STEP_PX,
            g.pcb_y[0] * STEP_PX,
            g.pcb_x[1] * STEP_PX,
            g.pcb_y[1] * STEP_PX,
        ],  # fmt: skip
        "feeders": [g.feeder_xy(f)[0] * STEP_PX for f in range(g.feeders)],
        "feeder_y": g.feeder_y * STEP_PX,
        "sd": None if sd is None else sd * STEP_PX,
    }


def _arms(positions: Sequence[dict[str, Any]], g: Geometry) -> dict[str, Any]:
    """The position trace per time step: times, both arms, placements, collisions."""
    return {
        "times": [int(p["time"]) for p in positions],
        "arm1": [v for p in positions for v in p["arm1"]],
        "arm2": [v for p in positions for v in p["arm2"]],
        "placed": [int(p["placed"]) for p in positions],
        "collide": [1 if _collide(p["arm1"], p["arm2"], g) else 0 for p in positions],  # fmt: skip
    }


def _collide(a1: Sequence[int], a2: Sequence[int], g: Geometry) -> bool:
    p1 = (a1[0] // STEP_PX, a1[1] // STEP_PX)
    p2 = (a2[0] // STEP_PX, a2[1] // STEP_PX)
    return g.dx(p1, p2) < 0 and g.dy(p1, p2) < 0


def _check_placed(placed_at: list[tuple[int, int]], positions: Sequence[dict[str, Any]]) -> None:
    """The host's ``placed`` at time ``t`` counts the placements started before ``t``
    (its record for ``t`` is written at the instant ``t - 1``)."""
    times = [t for t, _ in placed_at]
    for p in positions:
        t = int(p["time"])
        i = bisect_right(times, t - 1)
        derived = placed_at[i - 1][1] if i else 0
        if derived != p["placed"]:
            raise ValueError(
                f"at time {t} the host has placed {p['placed']} components, the net's "
                f"actions say {derived}: the workspace view does not follow this robot"
            )
