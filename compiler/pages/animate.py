"""A web page that plays a run: the net as graphviz draws it, marked step by step.

:func:`page` returns one self-contained HTML file (the SVG, the script, the style and the
run's data inline; no network access).  The data are the steps of a
:class:`~pnl.compiler.pages.trace_states.Timeline`, precomputed in Python: per event the
places it changes and the transitions whose enabling flips, and a full snapshot every
``timeline.every`` steps, so the page reaches any step from the nearest snapshot.

The page's contract (``docs/animate.md``): every place's SVG group carries
``data-place`` (qualified name) and ``data-tokens``, every transition's
``data-transition`` and ``data-enabled`` (``"true"``/``"false"``); ``window.pnl`` has
``step``, ``steps`` and ``goto(k)``; ``#step=K`` in the URL opens step ``K``.

>>> import pnl
>>> from pnl.compiler.pages.trace_states import timeline
>>> net = pnl.loads("net N { place A = 1, B; transition T: A -> B; }", "m.pnl")
>>> recs = [{"event": "begin", "net": "N", "seed": 0, "policy": "order"},
...         {"time": 0, "event": "fire", "seq": 0, "transition": "T",
...          "consumed": {"A": 1}, "produced": {"B": 1}}]
>>> data = page_data(timeline(net, recs))
>>> data["places"], data["n"], data["dm"], data["dmo"]
(['A', 'B'], 1, [0, -1, 1, 1], [0, 4])
"""

from __future__ import annotations

import html
import json
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import jinja2
from markupsafe import Markup

from pnl.compiler.analysis.verify import UNKNOWN, VIOLATED, Report
from pnl.compiler.formats.dot import run_dot, to_dot
from pnl.compiler.pages.trace_states import Timeline, load_timeline, timeline, witness_records
from pnl.fileio import write_text_atomic
from pnl.firing import capacities, is_enabled
from pnl.ir import Net

TEMPLATES = Path(__file__).parent / "templates"

_NODE = re.compile(r'<g id="(node\d+)" class="node">\s*<title>([^<]*)</title>')
_EDGE = re.compile(r'<g id="(edge\d+)" class="edge">\s*<title>([^<]*)</title>')
_CLUSTER = re.compile(r'<g id="(clust\d+)" class="cluster">\s*<title>([^<]*)</title>')


def page_data(tl: Timeline) -> dict[str, Any]:
    """The run as the page's script reads it (plain lists of integers, compact).

    ``k``/``s``/``a``: per event its kind (index in ``KINDS``), subject (transition or
    place index), seq and argument (finish time, tokens, firings); ``dt`` the clock
    increase; ``dm``/``dmo`` the (place, change) pairs of each event, flat, and their
    offsets; ``de``/``deo`` the same for the transitions whose enabling flips;
    ``snaps`` every ``every`` steps: marking ``m``, enabled ``e``, in flight ``f``
    (flat ``seq, transition, finish`` triples).
    """
    net = tl.net
    ev = tl.events
    dm: list[int] = []
    dmo = [0]
    de: list[int] = []
    deo = [0]
    for d, tg in zip(tl.deltas, tl.toggles, strict=True):
        for p, c in d:
            dm += (p, c)
        dmo.append(len(dm))
        de += tg
        deo.append(len(de))
    dt = []
    last = 0
    for e in ev:
        dt.append(e.time - last)
        last = e.time
    snaps = [
        {"m": list(s.marking), "e": list(s.enabled), "f": [x for f in s.in_flight for x in f]}
        for s in tl.snapshots
    ]
    return {
        "net": net.name,
        "header": tl.header,
        "places": list(net.place_names),
        "transitions": [t.name for t in net.transitions],
        "timed": [0 if t.timing.is_immediate else 1 for t in net.transitions],
        "clusters": {_cluster_name(i.path): ".".join(i.path) for i in net.instances},
        "untimed": "witness" in tl.header,
        "final": "witness" in tl.header,
        "n": len(ev),
        "every": tl.every,
        "k": [e.kind for e in ev],
        "s": [e.subject for e in ev],
        "q": [e.seq for e in ev],
        "a": [e.arg for e in ev],
        "dt": dt,
        "dm": dm,
        "dmo": dmo,
        "de": de,
        "deo": deo,
        "snaps": snaps,
    }


def _cluster_name(path: tuple[str, ...]) -> str:
    return "cluster_" + "__".join(path)


def _data(values: dict[str, str | int]) -> str:
    """The attributes ``data-KEY="VALUE"``, each value escaped."""
    return "".join(f' data-{k}="{html.escape(str(v))}"' for k, v in values.items())


def annotate_svg(svg: str, net: Net) -> str:
    """Graphviz's SVG of ``to_dot(net, tokens=False)`` with the page's data attributes.

    Places get ``data-place``/``data-tokens``, transitions ``data-transition``/
    ``data-enabled`` (initial marking), both ``data-cluster`` (their instance path);
    edges ``data-from``/``data-to``; clusters ``data-cluster``.
    """
    start = svg.find("<svg")
    svg = svg[start:] if start >= 0 else svg
    initial = net.initial_marking()
    enabled = set()
    caps = capacities(net)
    for t in net.transitions:
        if is_enabled(t, initial, caps):
            enabled.add(t.index)
    clusters = {_cluster_name(i.path): ".".join(i.path) for i in net.instances}

    def node(match: re.Match[str]) -> str:
        gid, title = match.group(1), html.unescape(match.group(2))
        kind, index = title[:1], title[1:]
        attrs = ""
        if kind == "p" and index.isdigit():
            p = net.places[int(index)]
            path = ".".join(p.path)
            attrs = _data({"place": p.name, "tokens": initial[p.index], "cluster": path})
            cls = "node place"
        elif kind == "t" and index.isdigit():
            t = net.transitions[int(index)]
            on = "true" if t.index in enabled else "false"
            path = ".".join(t.path)
            attrs = _data({"transition": t.name, "enabled": on, "cluster": path})
            cls = "node transition timed" if not t.timing.is_immediate else "node transition"
        else:
            cls = "node host"
            digits = title.lstrip("hinout")
            if digits.isdigit() and int(digits) < len(net.places):
                attrs = _data({"cluster": ".".join(net.places[int(digits)].path)})
        return f'<g id="{gid}" class="{cls}"{attrs}>\n<title>{match.group(2)}</title>'

    def edge(match: re.Match[str]) -> str:
        gid, title = match.group(1), html.unescape(match.group(2))
        a, _, b = title.partition("->")
        return (
            f'<g id="{gid}" class="edge"{_data({"from": a, "to": b})}>'
            f"\n<title>{match.group(2)}</title>"
        )

    def cluster(match: re.Match[str]) -> str:
        gid, title = match.group(1), html.unescape(match.group(2))
        path = clusters.get(title, title.removeprefix("cluster_").replace("__", "."))
        return (
            f'<g id="{gid}" class="cluster"{_data({"cluster": path})}>'
            f"\n<title>{match.group(2)}</title>"
        )

    svg = _NODE.sub(node, svg)
    svg = _EDGE.sub(edge, svg)
    return _CLUSTER.sub(cluster, svg)


def net_svg(net: Net) -> str:
    """The annotated SVG of ``net`` (runs graphviz's ``dot``; :class:`RuntimeError` if absent)."""
    return annotate_svg(run_dot(to_dot(net, tokens=False), "svg").decode("utf-8"), net)


def _script_json(value: object) -> str:
    """JSON safe inside ``<script>``: no ``</`` and no ``<!--``."""
    text = json.dumps(value, separators=(",", ":"))
    return text.replace("<", "\\u003c")


def _environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(str(TEMPLATES)),
        undefined=jinja2.StrictUndefined,
        autoescape=True,
        keep_trailing_newline=True,
    )


def page(
    tl: Timeline,
    title: str,
    svg: str | None = None,
    note: str = "",
    robot: dict[str, Any] | None = None,
) -> str:
    """The HTML page playing ``tl`` (``svg``: the annotated net, made by :func:`net_svg`
    when omitted; ``note``: a line under the title; ``robot``: the workspace of a robot
    run, from :func:`pnl.runtime.robot.view.workspace`, drawn beside the net)."""
    env = _environment()
    assets = {n: (TEMPLATES / n).read_text(encoding="utf-8") for n in ("page.css", "page.js")}
    return env.get_template("page.html.j2").render(
        title=title,
        note=note,
        net=tl.net.name,
        steps=tl.steps,
        svg=Markup(svg if svg is not None else net_svg(tl.net)),
        css=Markup(assets["page.css"]),
        js=Markup(assets["page.js"]),
        robot=robot is not None,
        data=Markup(_script_json(page_data(tl) | {"robot": robot})),
    )


def notebook_html(tl: Timeline, height: int = 640) -> str:
    """The page of ``tl`` inside a sandboxed ``<iframe srcdoc>``, for a notebook cell
    (the page's script and ids stay apart from the notebook's and from other pages)."""
    text = page(tl, f"{tl.net.name}: a run of {tl.steps} steps")
    return (
        f'<iframe class="pnl-animate" sandbox="allow-scripts" style="width: 100%; '
        f'height: {height}px; border: 1px solid #ccc" srcdoc="{html.escape(text, quote=True)}">'
        "</iframe>"
    )


def write_page(
    net: Net,
    trace: str | os.PathLike[str],
    output: str | os.PathLike[str],
    title: str | None = None,
    every: int = 64,
) -> Timeline:
    """Read the trace file ``trace`` of a run of ``net`` and write its page to ``output``
    (atomically).  Returns the timeline.  :class:`~pnl.diagnostics.PnlError` for a trace
    that is not a run of ``net``, :class:`RuntimeError` when graphviz is missing."""
    tl = load_timeline(net, trace, every)
    text = page(tl, title or f"{net.name}: {Path(trace).name}")
    write_text_atomic(output, text)
    return tl


def witness_page(net: Net, steps: Sequence[str], name: str, status: str = "violated") -> str:
    """The page playing the witness ``steps`` of the verdict ``name`` (a path of the
    verifier's untimed abstraction, see :func:`~pnl.compiler.pages.trace_states.witness_records`),
    its last marking highlighted."""
    tl = timeline(net, witness_records(net, steps, name))
    note = (
        f"witness: {name} {status}, {len(steps)} steps of the untimed abstraction; "
        "the last marking is highlighted (marked places in red)"
    )
    return page(tl, f"{net.name}: witness of {name}", note=note)


def write_witness_page(report: Report, output: str | os.PathLike[str]) -> str | None:
    """Write the page of the first violated verdict with a witness of ``report``
    (deadlock freedom, boundedness, then the model's properties in order), else of the
    first ``unknown`` one with a witness (a path of the abstraction, said so on the page);
    returns its name, or ``None`` (nothing written) when no verdict has a witness."""
    verdicts = [("deadlock_free", report.deadlock_free), ("bounded", report.bounded)]
    verdicts += [(name, v) for name, _, v in report.properties]
    for status in (VIOLATED, UNKNOWN):
        for name, v in verdicts:
            if v.status == status and v.witness is not None:
                text = witness_page(report.model, v.witness, name, status)
                write_text_atomic(output, text)
                return name
    return None
