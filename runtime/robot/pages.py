"""``pnlc experiment --html``: one web page per run of a sweep, and an index of them.

The runs drawn are those the experiment's ``[html]`` table selects (robots or
configurations, component counts, seeds; no table: every run).  Each page is made by running
the run once more from its inputs (:func:`pnl.runtime.robot.sweep.plan` gives them, seeded as
in the sweep) with the net's trace and the arms' positions recorded, by the page maker the
caller gives (:func:`pnl.commands.robot_page.sweep_page`: this package draws no page, the
page is the compiler's); the page's run must measure what the sweep stored (its steps and
completion), else it is an error: the page would show another run.

Pages go to ``DIR/html/<configuration>-n<count>-seed<seed>[-<settings>].html``, with
``DIR/html/index.html`` linking them beside their measures.  Every file is written
atomically.
"""

from __future__ import annotations

import html
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pnl.fileio import write_text_atomic
from pnl.runtime.robot.sweep import Run, SweepResult, describe, plan

# a run and its page's title -> the page and the measures of the run drawn (at least
# ``steps``, ``completed``, ``collisions``, ``placed``)
PageMaker = Callable[[Run, str], tuple[str, dict[str, Any]]]


class PageError(Exception):
    """A page that cannot be made, or whose run differs from the stored one."""


def selected_runs(result: SweepResult, out_dir: Path | None) -> list[Run]:
    """The runs of ``result``'s sweep that its experiment's ``[html]`` table selects."""
    exp = result.experiment
    runs, _ = plan(exp, result.seeds, out_dir)
    specs = {r.name: r for r in exp.robots}
    return [
        r for r in runs if exp.pages.wants(specs[r.robot], r.safety_distance, r.components, r.seed)
    ]


def page_name(run: Run) -> str:
    """The file name of ``run``'s page (letters, digits, ``-`` and ``_``)."""
    parts = [run.robot]
    if run.safety_distance is not None:
        parts.append(f"sd{run.safety_distance}")
    parts += [f"n{run.components}", f"seed{run.seed}"]
    parts += [f"{a}{v}" for a, v in run.settings]
    return re.sub(r"[^A-Za-z0-9_-]+", "_", "-".join(parts)) + ".html"


def write_pages(result: SweepResult, out_dir: Path, make: PageMaker) -> list[Path]:
    """Write the page of every selected run (made by ``make``) and the index under
    ``out_dir / "html"``; returns the paths written (the index last).  Raises
    :class:`PageError`, also for a ``ValueError`` or ``RuntimeError`` of ``make``."""
    stored = {row["run"]: row for row in result.rows}
    folder = out_dir / "html"
    folder.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    entries: list[tuple[str, str, dict[str, Any]]] = []
    for run in selected_runs(result, out_dir):
        row = stored.get(run.key[:16])
        if row is None:
            continue  # a failed run: reported by the sweep, nothing to draw
        label = describe(run)
        try:
            page, got = make(run, f"{result.experiment.name}: {label}")
        except (ValueError, RuntimeError) as err:
            raise PageError(f"{label}: {err}") from None
        if (got["steps"], got["completed"]) != (row["steps"], row["completed"]):
            raise PageError(
                f"{label}: the run drawn took {got['steps']} steps, the stored one "
                f"{row['steps']}: the stored runs come from other inputs (rerun the sweep)"
            )
        path = folder / page_name(run)
        write_text_atomic(path, page)
        written.append(path)
        entries.append((path.name, label, got))
    index = folder / "index.html"
    write_text_atomic(index, _index(result.experiment.title, entries))
    written.append(index)
    return written


def _index(title: str, entries: list[tuple[str, str, dict[str, Any]]]) -> str:
    rows = "\n".join(
        f'<tr><td><a href="{html.escape(name)}">{html.escape(label)}</a></td>'
        f"<td>{m['steps']}</td><td>{'yes' if m['completed'] else 'no'}</td>"
        f"<td>{m['collisions']}</td><td>{m['placed']}</td></tr>"
        for name, label, m in entries
    )
    t = html.escape(title)
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{t}: runs</title>
<style>body{{font:14px sans-serif;margin:2em}}td,th{{padding:2px 10px;text-align:left}}</style>
</head><body><h1>{t}</h1>
<table><thead><tr><th>run</th><th>steps</th><th>completed</th><th>collisions</th>
<th>placed</th></tr></thead>
<tbody>
{rows}
</tbody></table></body></html>
"""
