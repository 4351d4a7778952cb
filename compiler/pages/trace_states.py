"""The states of a run, step by step, rebuilt from its trace (``docs/runtime.md``, section 4).

Step ``k`` is the state after the trace's first ``k`` events (the ``begin`` header is not
an event): the marking, the tokens promised by firings in flight, the firings in flight
``(seq, transition, finish)`` and the transitions enabled by the marking (guards not
asked, as :meth:`pnl.runtime.Simulator.enabled`).  Step 0 is the initial marking.

:func:`read_trace` parses a JSON Lines file; :func:`timeline` checks every event against
the net (names, arcs, tokens available, ends of started firings) and records, per event,
the places it changes and the transitions whose enabling it flips, with a full snapshot
every ``every`` steps, so any step is rebuilt from the nearest snapshot by at most
``every - 1`` events.  A trace that is not a run of the net is an error at its line.

>>> import pnl
>>> net = pnl.loads("net N { place A = 1, B; transition T: A -> B delay 2; }", "m.pnl")
>>> recs = [{"event": "begin", "net": "N", "seed": 0, "policy": "order"},
...         {"time": 0, "event": "start", "seq": 0, "transition": "T", "finish": 2,
...          "consumed": {"A": 1}},
...         {"time": 2, "event": "end", "seq": 0, "transition": "T", "produced": {"B": 1}}]
>>> tl = timeline(net, recs)
>>> tl.steps, tl.marking(0), tl.marking(1), tl.marking(2)
(2, (1, 0), (0, 0), (0, 1))
>>> tl.in_flight(1), tl.enabled(0), tl.enabled(2), tl.time(2)
(((0, 0, 2),), (0,), (), 2)
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pnl.diagnostics import Diagnostic, PnlError
from pnl.firing import capacities, is_enabled
from pnl.ir import Net
from pnl.span import Source, Span

# Event kinds, in the order the page's data encode them.
KINDS = ("fire", "start", "end", "inject", "take", "stop")
FIRE, START, END, INJECT, TAKE, STOP = range(len(KINDS))

Record = dict[str, Any]


@dataclass(frozen=True, slots=True)
class Event:
    """One trace event: ``subject`` is a transition index (fire/start/end), a place
    index (inject/take) or -1 (stop); ``seq`` the firing's number (-1 for others);
    ``arg`` the finish time (start), the tokens (inject/take) or the firings (stop)."""

    kind: int
    subject: int
    time: int
    seq: int
    arg: int
    line: int


@dataclass(frozen=True, slots=True)
class Snapshot:
    marking: tuple[int, ...]
    enabled: tuple[int, ...]
    in_flight: tuple[tuple[int, int, int], ...]  # (seq, transition, finish), by seq


@dataclass(frozen=True)
class Timeline:
    """Every step of a run: see the module docstring."""

    net: Net
    header: Record
    events: tuple[Event, ...]
    deltas: tuple[tuple[tuple[int, int], ...], ...]  # per event: (place, change)
    toggles: tuple[tuple[int, ...], ...]  # per event: transitions whose enabling flipped
    snapshots: tuple[Snapshot, ...]  # snapshots[i] is step i * every
    every: int

    @property
    def steps(self) -> int:
        """The number of events: the steps are ``0 .. steps``."""
        return len(self.events)

    def _state(self, k: int) -> tuple[list[int], set[int], dict[int, tuple[int, int]]]:
        if not 0 <= k <= self.steps:
            raise IndexError(f"step {k} is outside 0..{self.steps}")
        snap = self.snapshots[k // self.every]
        m = list(snap.marking)
        en = set(snap.enabled)
        fl = {s: (t, f) for s, t, f in snap.in_flight}
        for i in range(k - k % self.every, k):
            for p, d in self.deltas[i]:
                m[p] += d
            en.symmetric_difference_update(self.toggles[i])
            ev = self.events[i]
            if ev.kind == START:
                fl[ev.seq] = (ev.subject, ev.arg)
            elif ev.kind == END:
                del fl[ev.seq]
        return m, en, fl

    def marking(self, k: int) -> tuple[int, ...]:
        """The marking at step ``k``."""
        return tuple(self._state(k)[0])

    def enabled(self, k: int) -> tuple[int, ...]:
        """Indices of the transitions enabled at step ``k``, increasing."""
        return tuple(sorted(self._state(k)[1]))

    def in_flight(self, k: int) -> tuple[tuple[int, int, int], ...]:
        """The firings in flight at step ``k`` as ``(seq, transition, finish)``, by seq."""
        fl = self._state(k)[2]
        return tuple((s, *fl[s]) for s in sorted(fl))

    def time(self, k: int) -> int:
        """The clock at step ``k`` (the time of event ``k``; 0 at step 0)."""
        return self.events[k - 1].time if k > 0 else 0

    def _repr_html_(self) -> str:
        """Jupyter shows a run as its animated page (:mod:`pnl.compiler.pages.animate`)."""
        from pnl.compiler.pages.animate import notebook_html

        return notebook_html(self)


def read_trace(path: str | os.PathLike[str]) -> tuple[list[Record], list[int], str]:
    """The records of a JSON Lines trace, their line numbers and the file's text.

    Every line that is not a JSON object is reported, all at once (:class:`PnlError`).
    """
    name = str(path)
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        problem = Diagnostic(Span(name, 0, 0, 0, 0), f"cannot read the trace: {err}")
        raise PnlError([problem]) from None
    records: list[Record] = []
    lines: list[int] = []
    problems: list[Diagnostic] = []
    loads = json.loads
    for no, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        try:
            rec = loads(line)
        except json.JSONDecodeError as err:
            problems.append(_diag(name, no, line, f"not JSON: {err.msg}", err.colno))
            continue
        if not isinstance(rec, dict):
            problems.append(_diag(name, no, line, "a trace record must be a JSON object"))
            continue
        records.append(rec)
        lines.append(no)
    if problems:
        raise PnlError(problems, {name: Source(name, text)})
    return records, lines, text


def load_timeline(net: Net, path: str | os.PathLike[str], every: int = 64) -> Timeline:
    """:func:`timeline` of the trace file ``path``; errors point at its lines."""
    records, lines, text = read_trace(path)
    try:
        return timeline(net, records, every, lines, str(path))
    except PnlError as err:  # the line index of a big trace is built only for its message
        raise PnlError(err.diagnostics, {str(path): Source(str(path), text)}) from None


def _diag(file: str, line: int, text: str, message: str, col: int = 1) -> Diagnostic:
    col = max(1, min(col, len(text) or 1))
    end = len(text) + 1 if col == 1 else col + 1
    return Diagnostic(Span(file, line, col, line, max(end, col + 1)), message)


class _Replayer:
    """Applies records to a marking, checking them against the net."""

    def __init__(self, net: Net) -> None:
        self.net = net
        self.m = list(net.initial_marking())
        self.pending = [0] * len(net.places)
        self.caps = capacities(net)
        self.fl: dict[int, tuple[int, int]] = {}
        self.en = {t.index for t in net.transitions if self._check(t.index)}
        readers: list[set[int]] = [set() for _ in net.places]
        for t in net.transitions:
            for p, _ in (*t.pre, *t.read, *t.inhibit):
                readers[p].add(t.index)
            for p, _ in t.post:
                if self.caps[p] is not None:
                    readers[p].add(t.index)
        self.readers = [tuple(sorted(r)) for r in readers]
        self.tix = {t.name: t.index for t in net.transitions}
        self.pix = {p.name: p.index for p in net.places}
        self.names = net.place_names
        self.want_pre = [self._arc_dict(t.pre) for t in net.transitions]
        self.want_post = [self._arc_dict(t.post) for t in net.transitions]

    def _arc_dict(self, arcs: Sequence[tuple[int, int]]) -> dict[str, int]:
        names = self.net.place_names
        return {names[p]: w for p, w in arcs if w}

    def _check(self, t: int) -> bool:
        return is_enabled(self.net.transitions[t], self.m, self.caps, self.pending)

    def snapshot(self) -> Snapshot:
        flights = tuple((s, *self.fl[s]) for s in sorted(self.fl))
        return Snapshot(tuple(self.m), tuple(sorted(self.en)), flights)

    def _arcs(self, rec: Record, key: str, want: dict[str, int]) -> None:
        got = rec.get(key)
        if got != want:
            raise ValueError(f"{key} {json.dumps(got)}, but the net's arcs are {json.dumps(want)}")

    def apply(self, rec: Record) -> tuple[Event, tuple[tuple[int, int], ...], tuple[int, ...]]:
        kind_name = rec.get("event")
        if kind_name not in KINDS:
            raise ValueError(f"unknown event {json.dumps(kind_name)}")
        kind = KINDS.index(kind_name)
        time = _int(rec, "time")
        change: dict[int, int] = {}
        touched: set[int] = set()
        seq, arg, subject = -1, 0, -1
        if kind in (FIRE, START, END):
            name = rec.get("transition")
            if not isinstance(name, str) or name not in self.tix:
                raise ValueError(f"unknown transition {json.dumps(name)}")
            tr = self.net.transitions[self.tix[name]]
            subject, seq = tr.index, _int(rec, "seq")
            if kind in (FIRE, START):
                self._arcs(rec, "consumed", self.want_pre[subject])
                for p, w in tr.pre:
                    change[p] = change.get(p, 0) - w
            if kind in (FIRE, END):
                self._arcs(rec, "produced", self.want_post[subject])
                for p, w in tr.post:
                    change[p] = change.get(p, 0) + w
            if kind == START:
                arg = _int(rec, "finish")
                if seq in self.fl:
                    raise ValueError(f"firing {seq} is already in flight")
                self.fl[seq] = (subject, arg)
                for p, w in tr.post:
                    self.pending[p] += w
                    touched.add(p)
            elif kind == END:
                started = self.fl.pop(seq, None)
                if started is None or started[0] != subject:
                    raise ValueError(f"firing {seq} of {name} ends but was not started")
                for p, w in tr.post:
                    self.pending[p] -= w
                    touched.add(p)
        elif kind in (INJECT, TAKE):
            name = rec.get("place")
            if not isinstance(name, str) or name not in self.pix:
                raise ValueError(f"unknown place {json.dumps(name)}")
            subject, arg = self.pix[name], _int(rec, "tokens")
            change[subject] = arg if kind == INJECT else -arg
        else:
            arg = _int(rec, "firings")
        for p, d in change.items():
            self.m[p] += d
            if self.m[p] < 0:
                raise ValueError(
                    f"place {self.names[p]} would hold {self.m[p]} tokens: "
                    "the trace is not a run of this net"
                )
        touched.update(change)
        flipped = set()
        for t in {u for p in touched for u in self.readers[p]}:
            now = self._check(t)
            if now != (t in self.en):
                flipped.add(t)
                if now:
                    self.en.add(t)
                else:
                    self.en.discard(t)
        deltas = tuple((p, d) for p, d in sorted(change.items()) if d)
        return Event(kind, subject, time, seq, arg, 0), deltas, tuple(sorted(flipped))


def witness_records(net: Net, steps: Sequence[str], name: str = "witness") -> list[Record]:
    """A witness of ``pnlc verify`` (transition names, ``T:start`` / ``T:finish``,
    ``host:fill:P`` / ``host:drain:P``) as trace records, header first, all at time 0
    (the verifier's abstraction is untimed); a ``T:finish`` ends the oldest ``T:start``.
    The header carries ``"witness": name``.  Unknown steps are a :class:`ValueError`.

    >>> import pnl
    >>> net = pnl.loads("net N { place A = 1, B; transition T: A -> B delay 2; }", "m.pnl")
    >>> [r["event"] for r in witness_records(net, ["T:start", "T:finish"])]
    ['begin', 'start', 'end']
    """
    names = net.place_names
    tix = {t.name: t for t in net.transitions}
    pix = set(names)
    out: list[Record] = [{"event": "begin", "net": net.name, "witness": name}]
    flying: dict[str, list[int]] = {}

    def arcs(a: Sequence[tuple[int, int]]) -> dict[str, int]:
        return {names[p]: w for p, w in a if w}

    for seq, step in enumerate(steps):
        base, _, part = step.rpartition(":")
        if step in tix:
            t = tix[step]
            out.append(
                {"time": 0, "event": "fire", "seq": seq, "transition": t.name,
                 "consumed": arcs(t.pre), "produced": arcs(t.post)}
            )  # fmt: skip
        elif part == "start" and base in tix:
            flying.setdefault(base, []).append(seq)
            out.append(
                {"time": 0, "event": "start", "seq": seq, "transition": base, "finish": 0,
                 "consumed": arcs(tix[base].pre)}
            )  # fmt: skip
        elif part == "finish" and base in tix and flying.get(base):
            started = flying[base].pop(0)
            out.append(
                {"time": 0, "event": "end", "seq": started, "transition": base,
                 "produced": arcs(tix[base].post)}
            )  # fmt: skip
        elif step.startswith(("host:fill:", "host:drain:")) and step.split(":", 2)[2] in pix:
            kind = "inject" if step.startswith("host:fill:") else "take"
            out.append({"time": 0, "event": kind, "place": step.split(":", 2)[2], "tokens": 1})
        else:
            raise ValueError(f"witness step {seq + 1}: {step!r} is not a step of net {net.name}")
    return out


def _int(rec: Record, key: str) -> int:
    v = rec.get(key)
    if not isinstance(v, int) or isinstance(v, bool):
        raise ValueError(f"'{key}' must be an integer, got {json.dumps(v)}")
    return v


def timeline(
    net: Net,
    records: Iterable[Record],
    every: int = 64,
    lines: Sequence[int] | None = None,
    file: str = "<trace>",
) -> Timeline:
    """The steps of the run whose records (header first) are ``records``.

    Raises :class:`PnlError` at the first record that does not fit ``net``
    (``lines[i]`` is the line of ``records[i]`` for the message).
    """
    if every < 1:
        raise ValueError("every must be at least 1")
    recs = list(records)
    if not recs or recs[0].get("event") != "begin":
        raise PnlError([Diagnostic(Span(file, 1, 1, 1, 2), "the trace has no 'begin' header")])
    header = recs[0]
    if header.get("net") != net.name:
        raise PnlError(
            [
                Diagnostic(
                    Span(file, lines[0] if lines else 1, 1, lines[0] if lines else 1, 2),
                    f"the trace is a run of net {json.dumps(header.get('net'))}, "
                    f"the model's net is {net.name}",
                )
            ]
        )
    rep = _Replayer(net)
    events: list[Event] = []
    deltas: list[tuple[tuple[int, int], ...]] = []
    toggles: list[tuple[int, ...]] = []
    snaps = [rep.snapshot()]
    for i, rec in enumerate(recs[1:], start=1):
        line = lines[i] if lines else i + 1
        try:
            ev, d, tg = rep.apply(rec)
        except ValueError as err:
            raise PnlError(
                [Diagnostic(Span(file, line, 1, line, 2), f"event {i}: {err}")]
            ) from None
        events.append(Event(ev.kind, ev.subject, ev.time, ev.seq, ev.arg, line))
        deltas.append(d)
        toggles.append(tg)
        if i % every == 0:
            snaps.append(rep.snapshot())
    return Timeline(net, header, tuple(events), tuple(deltas), tuple(toggles), tuple(snaps), every)
