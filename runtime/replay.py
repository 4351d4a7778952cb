"""Replaying witnesses: a list of qualified transition names fired with the atomic rule.

A witness (from ``pnlc verify``, or written by hand) is replayed from the
initial marking with :func:`pnl.firing.replay_sequence` (untimed, atomic firing,
capacities respected, guards and time ignored).  The result says whether
every step was enabled, and if not, which step was the first that was not.

:func:`load_witness` accepts

* a JSON list of names ``["T1", "arm1.GO"]`` or of objects with a
  ``"transition"`` (or ``"name"``) key;
* a JSON object holding such a list under ``"witness"``, ``"trace"``,
  ``"steps"``, ``"path"``, ``"transitions"`` or ``"names"``; or a
  ``"properties"`` list/object of such objects (select one with
  ``property=``; without it, the only one that has a witness);
* a trace of ``pnlc run --trace`` (JSON Lines): its ``fire`` events give the
  transition names; when it has timed firings (``start`` / ``end`` events) or host
  moves (``inject`` / ``take``), the steps of the verifier's abstraction
  (``T:start``, ``T:finish``, ``host:fill:P``, ``host:drain:P``), in trace order;
* plain text: names separated by commas, spaces or newlines (``#`` and
  ``//`` start comments).

>>> parse_witness('["A", {"transition": "B"}]')
['A', 'B']
>>> parse_witness("A, B\\nC  # done")
['A', 'B', 'C']
>>> parse_witness('{"event":"begin"}\\n{"event":"fire","transition":"A"}\\n{"event":"stop"}')
['A']
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any

from pnl.firing import Replay, replay_sequence
from pnl.ir import Net
from pnl.runtime.errors import SimulationError

_LIST_KEYS = ("witness", "trace", "steps", "path", "transitions", "names", "firings")


ReplayResult = Replay
"""What :func:`replay_witness` returns: ``ok``, ``markings`` (the markings visited, initial
first), ``failed_step`` (1-based number of the first step not enabled, ``None`` if ok) and
``detail`` (why it failed)."""


def parse_witness(text: str, prop: str | None = None) -> list[str]:
    """The transition names of a witness given as JSON or plain text."""
    stripped = text.strip()
    if stripped[:1] in ("[", "{"):
        try:
            data = json.loads(stripped)
        except json.JSONDecodeError as err:
            if err.msg == "Extra data" and stripped[:1] == "{":
                return _names_from_trace(stripped)
            raise SimulationError(f"witness is not valid JSON: {err}") from None
        if isinstance(data, dict) and "event" in data:
            return _names_from_trace(stripped)
        return _names_from_json(data, prop)
    names: list[str] = []
    for line in text.splitlines():
        line = re.split(r"#|//", line, maxsplit=1)[0]
        names.extend(n for n in re.split(r"[\s,]+", line) if n)
    return names


def _names_from_trace(text: str) -> list[str]:
    """The steps of a ``pnlc run --trace`` file (see the module docstring)."""
    events: list[dict[str, Any]] = []
    for i, line in enumerate(text.splitlines()):
        if not line.strip():
            continue
        try:
            record = json.loads(line)
        except json.JSONDecodeError as err:
            raise SimulationError(f"trace line {i + 1} is not valid JSON: {err.msg}") from None
        if not isinstance(record, dict) or not isinstance(record.get("event"), str):
            raise SimulationError(f"trace line {i + 1} is not an event record")
        events.append(record)
    abstract = any(e["event"] in ("start", "end", "inject", "take") for e in events)
    names: list[str] = []
    for e in events:
        kind = e["event"]
        if kind in ("fire", "start", "end") and not isinstance(e.get("transition"), str):
            raise SimulationError(f"trace event {kind} without a transition name")
        if kind == "fire":
            names.append(e["transition"])
        elif kind == "start":
            names.append(f"{e['transition']}:start")
        elif kind == "end":
            names.append(f"{e['transition']}:finish")
        elif kind in ("inject", "take") and abstract:
            tokens = e.get("tokens")
            if not isinstance(tokens, int) or not isinstance(e.get("place"), str):
                raise SimulationError(f"trace event {kind} without a place and a token count")
            move = "fill" if kind == "inject" else "drain"
            names.extend([f"host:{move}:{e['place']}"] * tokens)
    return names


def load_witness(source: str, prop: str | None = None) -> list[str]:
    """Names from the file ``source`` if it exists, else from ``source`` itself
    (``"T1,T2,T3"``)."""
    path = Path(source)
    try:
        is_file = path.is_file()
    except OSError:  # e.g. a step list longer than a file name may be
        is_file = False
    if is_file:
        try:
            text = path.read_text(encoding="utf-8")
        except (OSError, UnicodeDecodeError) as err:
            raise SimulationError(f"cannot read witness {source}: {err}") from None
        try:
            return parse_witness(text, prop)
        except SimulationError as err:
            raise SimulationError(f"{source}: {err.message}") from None
    if source.strip().endswith((".json", ".txt")):
        raise SimulationError(f"witness file {source} does not exist")
    return parse_witness(source, prop)


def _names_from_json(data: Any, prop: str | None) -> list[str]:
    if isinstance(data, list):
        out: list[str] = []
        for i, item in enumerate(data):
            name = item.get("transition", item.get("name")) if isinstance(item, dict) else item
            if isinstance(name, str):
                out.append(name)
            else:
                raise SimulationError(
                    f"witness step {i + 1} is neither a transition name nor an object "
                    "with a 'transition' key"
                )
        return out
    if isinstance(data, dict):
        props = data.get("properties")
        if prop is not None and isinstance(data.get(prop), dict) and not _is_property(props, prop):
            return _names_from_json(data[prop], None)  # e.g. "deadlock_free" of pnlc verify
        if props is not None:
            return _names_from_properties(props, prop)
        for key in _LIST_KEYS:
            value = data.get(key)
            if isinstance(value, list):
                return _names_from_json(value, prop)
            if isinstance(value, dict):
                return _names_from_json(value, prop)
        raise SimulationError(
            "witness object has no list of steps (expected one of the keys "
            + ", ".join(repr(k) for k in _LIST_KEYS)
            + " or 'properties')"
        )
    raise SimulationError("witness JSON must be a list of names or an object")


def _is_property(props: Any, name: str) -> bool:
    if isinstance(props, dict):
        return name in props
    if isinstance(props, list):
        return any(isinstance(v, dict) and v.get("name") == name for v in props)
    return False


def _names_from_properties(props: Any, prop: str | None) -> list[str]:
    items: list[tuple[str, Any]] = []
    if isinstance(props, dict):
        items = [(str(k), v) for k, v in props.items()]
    elif isinstance(props, list):
        items = [
            (str(v.get("name", i)) if isinstance(v, dict) else str(i), v)
            for i, v in enumerate(props)
        ]
    else:
        raise SimulationError("'properties' must be a list or an object")

    def has_witness(v: Any) -> bool:
        return isinstance(v, dict) and any(isinstance(v.get(k), list | dict) for k in _LIST_KEYS)

    if prop is not None:
        for name, v in items:
            if name == prop:
                if not has_witness(v):
                    raise SimulationError(f"property {prop} has no witness in this file")
                return _names_from_json(v, None)
        raise SimulationError(
            f"no property {prop!r} in the witness file (it has: "
            + ", ".join(n for n, _ in items)
            + ")"
        )
    with_w = [(n, v) for n, v in items if has_witness(v)]
    if len(with_w) == 1:
        return _names_from_json(with_w[0][1], None)
    if not with_w:
        raise SimulationError("no property in the witness file has a witness")
    raise SimulationError(
        "several properties have witnesses ("
        + ", ".join(n for n, _ in with_w)
        + "): choose one with --property"
    )


def is_abstract_step(name: str) -> bool:
    """Is ``name`` a step of ``pnlc verify``'s abstraction (``T:start``, ``T:finish``,
    ``host:fill:P``, ``host:drain:P``)?"""
    return name.endswith((":start", ":finish")) or name.startswith(("host:fill:", "host:drain:"))


def replay_witness(net: Net, names: list[str]) -> Replay:
    """Replay ``names`` with :func:`pnl.firing.replay_sequence`.  Unknown names are a
    :class:`SimulationError`; a non-enabled step is a failed :class:`~pnl.firing.Replay`."""
    known = {t.name for t in net.transitions}
    unknown = [n for n in names if n not in known]
    abstract = [n for n in unknown if is_abstract_step(n)]
    if abstract:
        raise SimulationError(
            f"witness step {names.index(abstract[0]) + 1} ({abstract[0]}) is a step of the "
            "verifier's untimed abstraction, not a transition: replay it with the "
            "abstraction's rule (pnlc run --replay does, or pnl.compiler.analysis.verify.replay)"
        )
    if unknown:
        raise SimulationError(
            f"witness names transitions that are not in net {net.name}: "
            + ", ".join(dict.fromkeys(unknown))
        )
    return replay_sequence(net, names)
