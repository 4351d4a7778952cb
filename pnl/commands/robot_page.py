"""The web page of one robot run: the net's timeline beside the workspace (``docs/animate.md``).

Shared by ``pnlc robot --html`` (a run the command has just made) and ``pnlc experiment
--html`` (runs of a sweep, made again from their inputs: every run is seeded, so the run
drawn is the run measured; :mod:`pnl.runtime.robot.pages` picks the runs, checks them
against the stored ones and writes the index).  This module belongs to the command layer,
the one place that may join :mod:`pnl.runtime` (the run and the workspace,
:mod:`pnl.runtime.robot.view`) and :mod:`pnl.compiler` (the page).
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

from pnl.ir import Net
from pnl.runtime.robot.components import Component
from pnl.runtime.robot.geometry import GEOMETRY, Geometry

if TYPE_CHECKING:
    from pnl.runtime.robot.sweep import Run

# the timeline's snapshot interval: jumps replay at most this many events
EVERY = 64

Files = Sequence[Component] | Mapping[int, Sequence[Component]]


def page_of_records(
    net: Net,
    files: Files,
    records: list[dict[str, Any]],
    positions: str,
    sd: int | None,
    title: str,
    geometry: Geometry = GEOMETRY,
) -> str:
    """The page of a finished run from its net trace ``records`` (header first) and its
    position trace ``positions`` (JSON Lines); ``ValueError`` when they do not fit."""
    from pnl.compiler.pages.animate import page
    from pnl.compiler.pages.trace_states import timeline
    from pnl.runtime.robot.view import workspace

    tl = timeline(net, records, EVERY)
    pos = [json.loads(line) for line in positions.splitlines() if line.strip()]
    robot = workspace(net, files, records, pos, sd, EVERY, geometry)
    return page(tl, title, robot=robot)


def run_page(
    net: Net,
    files: Files,
    sd: int | None,
    title: str,
    *,
    pcbs: int = 1,
    geometry: Geometry = GEOMETRY,
    retreat: int = 0,
) -> tuple[str, dict[str, Any]]:
    """Run ``net`` on ``files`` once more and return its page and its measures (``steps``,
    ``completed``, ``collisions``, ``placed``), for checking against a stored run."""
    from pnl.runtime.robot.run import run_recorded

    run = run_recorded(net, files, sd, pcbs, record=True, geometry=geometry, retreat=retreat)
    assert run.records is not None and run.positions is not None
    html = page_of_records(net, files, run.records, run.positions, sd, title, geometry)
    res = run.result
    measures = {
        "steps": res.steps,
        "completed": res.completed,
        "collisions": res.collisions,
        "placed": res.placed,
    }
    return html, measures


def sweep_page(run: Run, title: str) -> tuple[str, dict[str, Any]]:
    """:func:`run_page` of one run of a sweep, from its inputs (the page maker that
    :func:`pnl.runtime.robot.pages.write_pages` is given by ``pnlc experiment --html``)."""
    return run_page(
        run.net,
        run.files,
        run.safety_distance,
        title,
        pcbs=run.pcbs,
        geometry=run.geometry,
        retreat=run.retreat,
    )
