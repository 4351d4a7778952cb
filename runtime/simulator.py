"""The discrete-event interpreter of the Net IR (timed semantics of ``docs/runtime.md``).

Tokens are consumed when a transition starts and produced when its time
has passed; conflicts go to the highest priority, then to the declared
order (policy ``"order"``) or to a seeded uniform choice (``"random"``).
Enabling is incremental: after a change of ``m[p]`` or ``pending[p]`` only
the transitions that read ``p`` (pre, read, inhibit, or a capacity-bounded
post arc) are re-checked, so the cost of a firing does not grow with the
size of the net.

>>> from pnl.build import NetBuilder
>>> from pnl.ir import Timing, TimingKind
>>> b = NetBuilder("tick")
>>> b.place("A", initial=1); b.place("B")
0
1
>>> b.transition("T", pre={"A": 1}, post={"B": 1}, timing=Timing(TimingKind.FIXED, delay=5))
0
>>> sim = Simulator(b.build())
>>> result = sim.run()
>>> result.reason, sim.now, sim.marking
('quiescent', 5, (0, 1))
"""

from __future__ import annotations

import bisect
import heapq
import math
from collections.abc import Sequence
from dataclasses import dataclass

from pnl.firing import zero_time
from pnl.ir import HostRole, Net, TimingKind, Transition
from pnl.runtime.errors import (
    CapacityError,
    HostError,
    ReentrancyError,
    SimulationError,
    ZenoError,
)
from pnl.runtime.host import Host
from pnl.runtime.kernels import Kernels
from pnl.runtime.prng import Prng
from pnl.runtime.stats import Stats
from pnl.runtime.trace import TraceSink

POLICIES = ("order", "random")
DEFAULT_MAX_FIRINGS_PER_INSTANT = 100_000
MAX_TIME = 1 << 62  # finish times above this are an error (C uses int64_t)
MAX_MEAN = 1e15  # larger exponential means are refused (samples stay far below MAX_TIME)

_NEVER = MAX_TIME + 1  # the calendar's last time: nothing finishes or wakes then
_FIXED, _EXP, _UNI = 0, 1, 2  # how a start's duration is found (immediate: _FIXED, 0 ticks)
_KIND_CODE = {
    TimingKind.IMMEDIATE: _FIXED,
    TimingKind.FIXED: _FIXED,
    TimingKind.EXPONENTIAL: _EXP,
    TimingKind.UNIFORM: _UNI,
}


@dataclass(frozen=True, slots=True)
class RunResult:
    """Why and where :meth:`Simulator.run` stopped.

    ``reason``: ``"until"`` (time limit reached), ``"quiescent"`` (nothing
    enabled, nothing in flight: dead, or waiting for host input) or
    ``"max_firings"``.  ``firings`` counts the starts of this call.
    """

    reason: str
    now: int
    firings: int
    total_firings: int


class Simulator:
    """A timed run of ``net``.  See ``docs/runtime.md`` for the exact semantics.

    ``host``: the :class:`~pnl.runtime.host.Host` answering guards and actions
    (required when the net has any); ``seed``: PRNG seed in ``0 .. 2**64-1``;
    ``policy``: ``"order"`` or ``"random"``; ``trace``: a sink receiving one
    record per event (:class:`~pnl.runtime.trace.MemoryTrace`,
    :class:`~pnl.runtime.trace.JsonlTrace`), or ``None``.
    """

    def __init__(
        self,
        net: Net,
        host: Host | None = None,
        seed: int = 0,
        policy: str = "order",
        max_firings_per_instant: int = DEFAULT_MAX_FIRINGS_PER_INSTANT,
        trace: TraceSink | None = None,
    ) -> None:
        if policy not in POLICIES:
            raise SimulationError(f"unknown policy {policy!r}: expected one of {POLICIES}")
        if max_firings_per_instant < 1:
            raise SimulationError(
                f"max_firings_per_instant must be >= 1, not {max_firings_per_instant}"
            )
        self.net = net
        self.host = host
        self.seed = seed
        self.policy = policy
        self.max_firings_per_instant = max_firings_per_instant
        try:
            self.rng = Prng(seed)
        except (TypeError, ValueError) as err:
            raise SimulationError(str(err)) from None
        self._trace = trace
        _check_timings(net)
        if host is None:
            _check_no_host_calls(net)

        n_p, n_t = len(net.places), len(net.transitions)
        self._names = [p.name for p in net.places]
        self._tnames = [t.name for t in net.transitions]
        self._host_role = [p.host for p in net.places]
        self._prio = [t.priority for t in net.transitions]
        order = sorted(range(n_t), key=lambda i: (-self._prio[i], i))
        rank = [0] * n_t
        for r, i in enumerate(order):
            rank[i] = r
        self._rank = rank
        self._by_rank = order
        self._guarded = any(t.guard is not None for t in net.transitions)
        self._fast = policy == "order" and not self._guarded
        self._k = Kernels(net, rank)
        self._level_end = _level_ends(self._prio, order)
        self._one_level = len(set(self._prio)) <= 1  # one priority: all candidates tie
        self._m = self._k.m
        self._readers = _readers(net)
        # single: the start also finishes (no action and zero time): one kernel does both
        self._single = [t.action is None and zero_time(t.timing) for t in net.transitions]
        # how long a start lasts: by kind[t], base[t] ticks (immediate: 0) or a draw
        self._kind = [_KIND_CODE[t.timing.kind] for t in net.transitions]
        self._base = [_base_delay(t) for t in net.transitions]
        self._mean = [t.timing.mean for t in net.transitions]
        self._low = [t.timing.low for t in net.transitions]
        self._high = [t.timing.high for t in net.transitions]
        self._has_action = [t.action is not None for t in net.transitions]
        self._consumed_rec = [self._arc_record(t.pre) for t in net.transitions]
        self._produced_rec = [self._arc_record(t.post) for t in net.transitions]

        self.now = 0
        self.firings = 0  # total starts since construction (= the next seq)
        self._fired = [0] * n_t
        self._start_sum = [0] * n_t  # sum of start times, for the time averages
        self._finish_sum = [0] * n_t  # sum of (planned) finish times, set at the start
        self._host_sum = [0] * n_p  # sum of time * delta of host edits
        # in-flight firings: a calendar of finish time -> [(seq, t), ...] in start order
        # (a wake_at time is a bucket too, empty unless something finishes then), and a
        # heap of its distinct times plus `_NEVER`, never popped; (finish, seq) order is
        # bucket order
        self._cal: dict[int, list[tuple[int, int]]] = {}
        self._times: list[int] = [_NEVER]
        self._fresh = True  # the instant at `now` still has to be processed
        self._busy = False
        self._in_guard = False
        self._host_changed = False
        if trace is not None:
            trace.write({"event": "begin", "net": net.name, "seed": seed, "policy": policy})
        if host is not None:
            host.attach(self)

    # ------------------------------------------------------------------ queries

    @property
    def marking(self) -> tuple[int, ...]:
        return tuple(self._m)

    @property
    def pending(self) -> tuple[int, ...]:
        """``pending[p]``: tokens promised to ``p`` by the firings in flight."""
        out = [0] * len(self._m)
        post = self.net.transitions
        for bucket in self._cal.values():
            for _, t in bucket:
                for p, w in post[t].post:
                    out[p] += w
        return tuple(out)

    def tokens(self, place: str | int) -> int:
        return self._m[self._place(place)]

    def in_flight(self) -> list[tuple[int, int, str]]:
        """The in-flight firings as ``(finish, seq, transition name)``, earliest first."""
        return [(f, s, self._tnames[t]) for f in sorted(self._cal) for s, t in self._cal[f]]

    def enabled(self) -> list[str]:
        """Names of the transitions enabled now (guards not asked), in declared order."""
        en = self._k.en
        return [self._tnames[t] for t in range(len(en)) if en[t]]

    def stats(self) -> Stats:
        """Firings per transition, time-averaged tokens per place, throughput."""
        now = self.now
        m = self._m
        completed = list(self._fired)
        done_sum = list(self._finish_sum)
        for finish, bucket in self._cal.items():  # firings in flight have not completed
            for _, t in bucket:
                completed[t] -= 1
                done_sum[t] -= finish
        if now > 0:
            # integral of m[p] over [0, now] = m[p] * now - sum(time * delta) over its changes
            acc = list(self._host_sum)
            for tr in self.net.transitions:
                for p, w in tr.pre:
                    acc[p] -= w * self._start_sum[tr.index]
                for p, w in tr.post:
                    acc[p] += w * done_sum[tr.index]
            mean = tuple((m[p] * now - acc[p]) / now for p in range(len(m)))
        else:
            mean = tuple(float(v) for v in m)
        return Stats(
            net=self.net.name,
            elapsed=now,
            transitions=tuple(self._tnames),
            places=tuple(self._names),
            firings=tuple(self._fired),
            completions=tuple(completed),
            mean_tokens=mean,
            final_marking=tuple(m),
        )

    # ------------------------------------------------------------- host access

    def inject(self, place: str | int, n: int = 1) -> None:
        """Put ``n >= 1`` tokens into the ``host in`` place ``place``."""
        p = self._place(place)
        if self._host_role[p] is not HostRole.INPUT:
            raise HostError(
                f"cannot inject into {self._names[p]}: only 'host in' places take host tokens",
                self.net.places[p].origin,
            )
        if n < 1:
            raise HostError(f"inject into {self._names[p]}: n must be >= 1, not {n}")
        cap = self.net.places[p].capacity
        if cap is not None and self._m[p] + self._k.pd[p] + n > cap:
            raise CapacityError(
                f"inject of {n} into {self._names[p]} would exceed its capacity {cap} "
                f"(it holds {self._m[p]}, {self._k.pd[p]} more in flight)",
                self.net.places[p].origin,
            )
        self._host_edit(p, n, "inject")

    def take(self, place: str | int, n: int | None = None) -> int:
        """Remove up to ``n`` tokens (all when ``None``) from the ``host out`` place
        ``place``; returns how many were taken."""
        p = self._place(place)
        if self._host_role[p] is not HostRole.OUTPUT:
            raise HostError(
                f"cannot take from {self._names[p]}: only 'host out' places are drained "
                "by the host",
                self.net.places[p].origin,
            )
        if n is not None and n < 0:
            raise HostError(f"take from {self._names[p]}: n must be >= 0, not {n}")
        k = self._m[p] if n is None else min(n, self._m[p])
        if k:
            self._host_edit(p, -k, "take")
        return k

    def wake_at(self, time: int) -> None:
        """Ask for an instant at ``time`` (> now) even if nothing finishes then."""
        if time <= self.now:
            raise HostError(f"wake_at({time}): the time must be later than now ({self.now})")
        if time > MAX_TIME:
            raise SimulationError(f"wake_at({time}): time overflow (limit 2**62)")
        if time not in self._cal:
            self._cal[time] = []
            heapq.heappush(self._times, time)

    def _host_edit(self, p: int, delta: int, event: str) -> None:
        if self._in_guard:
            raise HostError(
                f"{event} of {self._names[p]} inside a guard: guards must not change the marking"
            )
        self._m[p] += delta
        self._host_sum[p] += self.now * delta
        check = self._k.check
        for u in self._readers[p]:
            check[u]()
        self._host_changed = True
        if not self._busy:
            self._fresh = True  # the current instant must look at the new tokens
        if self._trace is not None:
            self._trace.write(
                {"time": self.now, "event": event, "place": self._names[p], "tokens": abs(delta)}
            )

    # ---------------------------------------------------------------- running

    def run(self, until: int | None = None, max_firings: int | None = None) -> RunResult:
        """Run until the time limit, quiescence, or ``max_firings`` starts in this call."""
        if self._busy:
            raise ReentrancyError("a host hook called run() or step() of its own simulator")
        if until is not None and until < 0:
            raise SimulationError(f"until must be >= 0, not {until}")
        if max_firings is not None and max_firings < 0:
            raise SimulationError(f"max_firings must be >= 0, not {max_firings}")
        first = self.firings
        limit = MAX_TIME if until is None else min(until, MAX_TIME)  # no time is later
        stop = -1 if max_firings is None else first + max_firings
        self._busy = True
        try:
            reason = "max_firings" if max_firings == 0 else self._loop(limit, stop, False)
        finally:
            self._busy = False
        if self._trace is not None:
            self._trace.write(
                {"time": self.now, "event": "stop", "reason": reason, "firings": self.firings}
            )
        return RunResult(reason, self.now, self.firings - first, self.firings)

    def step(self) -> bool:
        """Process one instant (the current one if not yet done, else the next one);
        ``False`` when the run is quiescent."""
        if self._busy:
            raise ReentrancyError("a host hook called run() or step() of its own simulator")
        self._busy = True
        try:
            return self._loop(MAX_TIME, -1, one_instant=True) != "quiescent"
        finally:
            self._busy = False

    def _loop(self, until: int, stop: int, one_instant: bool) -> str:
        """The instants of ``docs/runtime.md`` section 2, everything hot in locals.

        ``until``: the time limit (:data:`MAX_TIME` for none); ``stop``: the value of
        :attr:`firings` after which to stop (``-1`` for none).  The rare branches (host
        actions and rounds, trace records, errors) are calls; the firing and the
        completions are inline, as a call per firing costs measurable speed.
        """
        firings = self.firings
        k = self._k
        cands, by_rank, level_end = k.cands, self._by_rank, self._level_end
        plain_random = self.policy == "random" and not self._guarded
        one_level = self._one_level
        below, bisect_left = self.rng.below, bisect.bisect_left
        consume, produce, finish, fire, promise = (
            k.consume,
            k.produce,
            k.finish,
            k.fire,
            k.promise,
        )
        single, has_action, kind, base = self._single, self._has_action, self._kind, self._base
        mean, low, high = self._mean, self._low, self._high
        fired, ssum, fsum = self._fired, self._start_sum, self._finish_sum
        cal, times = self._cal, self._times
        heappop, heappush = heapq.heappop, heapq.heappush
        trace, host, fast, rng = self._trace, self.host, self._fast, self.rng
        cap = self.max_firings_per_instant
        now = self.now
        starts = 0  # starts and host rounds at `now` in this call, bounded by `cap`
        fresh = self._fresh  # hooks cannot change it while the loop runs (busy)
        try:
            while True:
                if fresh:
                    if now > until:
                        return "until"
                    # 1. completions, in (finish, seq) order (a wake's bucket is empty)
                    while times[0] <= now:
                        for seq, t in cal.pop(heappop(times)):
                            finish[t]()
                            if trace is not None:
                                trace.write(self._end_record(now, seq, t))
                    while True:
                        # 2. the selection loop
                        if not cands:
                            t = -1
                        elif fast:
                            t = by_rank[cands[0]]
                        elif plain_random:
                            r = cands[0]
                            count = len(cands) if one_level else bisect_left(cands, level_end[r])
                            if count > 1:
                                r = cands[below(count)]
                            t = by_rank[r]
                        else:
                            self.firings = firings
                            t = self._select_general()
                        if t < 0:
                            # 3. the host, after the selection loop has quiesced
                            if host is None:
                                break
                            self.firings = firings
                            starts = self._host_round(now, starts)
                            if not starts:
                                break  # (starts is dead until the next instant resets it)
                            continue
                        starts += 1
                        if starts > cap:
                            raise self._zeno(t, now)
                        seq = firings
                        firings += 1
                        fired[t] += 1
                        ssum[t] += now
                        if single[t]:
                            fire[t]()
                            fsum[t] += now
                            d = 0
                        else:
                            consume[t]()
                            if has_action[t]:
                                self.firings = firings
                                self._action(t)
                            kd = kind[t]
                            if kd == _FIXED:
                                d = base[t]
                            elif kd == _EXP:
                                d = base[t] + rng.exponential_ticks(mean[t])
                            else:
                                d = rng.uniform_int(low[t], high[t])
                            if d == 0:
                                produce[t]()
                                fsum[t] += now
                            else:
                                fin = now + d
                                fsum[t] += fin
                                if fin > MAX_TIME:
                                    raise self._overflow(t, fin)
                                q = promise[t]
                                if q is not None:
                                    q()
                                bucket = cal.get(fin)
                                if bucket is None:
                                    cal[fin] = [(seq, t)]
                                    heappush(times, fin)
                                else:
                                    bucket.append((seq, t))
                        if trace is not None:
                            trace.write(self._start_record(now, seq, t, d))
                        if firings == stop:
                            return "max_firings"
                    fresh = False
                    if one_instant:
                        return "step"
                # 4. advance the clock (to the earliest finish or wake)
                nxt = times[0]
                if nxt > until:
                    now, reason = self._stopped(now, nxt, until)
                    return reason
                now = nxt
                self.now = now  # hooks read it
                starts = 0
                fresh = True
        finally:
            self.firings = firings
            self.now = now
            self._fresh = fresh

    def _stopped(self, now: int, nxt: int, until: int) -> tuple[int, str]:
        """Where and why the run stops when the next time ``nxt`` is past ``until``
        (:data:`MAX_TIME` at most): the clock stays at ``now`` when nothing is pending
        (``nxt`` is ``_NEVER``), else it goes to ``until``."""
        if nxt == _NEVER:
            return now, "quiescent"
        return max(now, until), "until"

    def _end_record(self, now: int, seq: int, t: int) -> dict[str, object]:
        """The trace record of the completion of firing ``seq`` of transition ``t``."""
        return {
            "time": now,
            "event": "end",
            "seq": seq,
            "transition": self._tnames[t],
            "produced": self._produced_rec[t],
        }

    def _start_record(self, now: int, seq: int, t: int, d: int) -> dict[str, object]:
        """The trace record of the start of firing ``seq`` of ``t`` lasting ``d`` ticks: a
        ``fire`` record (consumed and produced at once) when ``d == 0``, else ``start``."""
        if d == 0:
            return {
                "time": now,
                "event": "fire",
                "seq": seq,
                "transition": self._tnames[t],
                "consumed": self._consumed_rec[t],
                "produced": self._produced_rec[t],
            }
        return {
            "time": now,
            "event": "start",
            "seq": seq,
            "transition": self._tnames[t],
            "finish": now + d,
            "consumed": self._consumed_rec[t],
        }

    def _action(self, t: int) -> None:
        """Run the host action of ``t`` (its tokens are consumed, :attr:`firings` is set)."""
        tr = self.net.transitions[t]
        assert self.host is not None and tr.action is not None
        self.host.action(tr.action, tr)

    def _host_round(self, now: int, starts: int) -> int:
        """Step 2.3: call the host's ``on_instant``; ``starts + 1`` when it changed the
        marking (the selection loop runs again), else 0.  Raises :class:`ZenoError` past
        ``max_firings_per_instant``."""
        assert self.host is not None
        self._host_changed = False
        self.host.on_instant(now)
        if not self._host_changed:
            return 0
        if starts + 1 > self.max_firings_per_instant:
            raise ZenoError(
                f"more than {self.max_firings_per_instant} firings and host rounds at time "
                f"{now}: the host keeps changing the marking"
            )
        return starts + 1

    def _zeno(self, t: int, now: int) -> ZenoError:
        """The error for one start too many in the instant (``t`` was chosen last)."""
        return ZenoError(
            f"more than {self.max_firings_per_instant} firings at time {now} (last "
            f"chosen: {self._tnames[t]}): a loop of zero-time firings (zeno)",
            self.net.transitions[t].origin,
            "raise max_firings_per_instant if this is intended",
        )

    def _overflow(self, t: int, fin: int) -> SimulationError:
        """The error for a start of ``t`` whose finish time ``fin`` is past :data:`MAX_TIME`."""
        return SimulationError(
            f"transition {self._tnames[t]}: finish time {fin} overflows the clock (limit 2**62)",
            self.net.transitions[t].origin,
        )

    def _select_general(self) -> int:
        """Selection with guards and/or policy ``random`` (section 2, step 2.2)."""
        cands = self._k.cands
        if not cands:
            return -1
        by_rank = self._by_rank
        if not self._guarded:  # policy random: the tied level is a slice of `cands`
            first = cands[0]
            count = bisect.bisect_left(cands, self._level_end[first])
            if count == 1:
                return by_rank[first]
            return by_rank[cands[self.rng.below(count)]]
        host = self.host
        assert host is not None
        transitions = self.net.transitions
        order = self.policy == "order"
        tied: list[int] = []
        end = -1
        for r in list(cands):  # a copy: guards are pure, but be safe
            if tied and r >= end:
                break
            t = by_rank[r]
            tr = transitions[t]
            if tr.guard is not None:
                self._in_guard = True
                try:
                    ok = host.guard(tr.guard, tr)
                finally:
                    self._in_guard = False
                if not ok:
                    continue
            if order:
                return t
            if not tied:
                end = self._level_end[r]
            tied.append(t)
        if not tied:
            return -1
        if len(tied) == 1:
            return tied[0]
        return tied[self.rng.below(len(tied))]

    # ---------------------------------------------------------------- helpers

    def _place(self, place: str | int) -> int:
        if not isinstance(place, str):
            if isinstance(place, bool) or not 0 <= place < len(self._m):
                raise HostError(f"no place with index {place}")
            return place
        try:
            return self.net.place_index(place)
        except KeyError:
            raise HostError(f"no place named {place!r} in net {self.net.name}") from None

    def _arc_record(self, arcs: Sequence[tuple[int, int]]) -> dict[str, int]:
        return {self._names[p]: w for p, w in arcs}


def _check_no_host_calls(net: Net) -> None:
    """Raise :class:`HostError` (at the transition) if ``net`` has a guard or an action:
    a run without a host cannot answer them."""
    for t in net.transitions:
        call = t.guard if t.guard is not None else t.action
        if call is not None:
            kind = "guard" if t.guard is not None else "action"
            raise HostError(
                f"transition {t.name} has the host {kind} {call}: this model needs a host program",
                t.origin,
            )


def _level_ends(prio: Sequence[int], order: Sequence[int]) -> list[int]:
    """For each rank of ``order`` (transitions by decreasing priority, then index), the
    first rank of the next lower priority level (``len(order)`` for the lowest level)."""
    n_t = len(order)
    level_end = [n_t] * n_t
    for r in range(n_t - 2, -1, -1):
        same = prio[order[r]] == prio[order[r + 1]]
        level_end[r] = level_end[r + 1] if same else r + 1
    return level_end


def _readers(net: Net) -> list[tuple[int, ...]]:
    """For each place, the transitions whose enabling depends on its marking (pre, read
    and inhibitor arcs, and post arcs on a place with a capacity), in index order."""
    readers: list[set[int]] = [set() for _ in net.places]
    for t in net.transitions:
        for p, _ in (*t.pre, *t.read, *t.inhibit):
            readers[p].add(t.index)
        for p, _ in t.post:
            if net.places[p].capacity is not None:
                readers[p].add(t.index)
    return [tuple(sorted(r)) for r in readers]


def _base_delay(t: Transition) -> int:
    """The fixed part of a start's duration (``delay`` for fixed and exponential timings)."""
    fixed = t.timing.kind in (TimingKind.FIXED, TimingKind.EXPONENTIAL)
    return t.timing.delay if fixed else 0


def _check_timings(net: Net) -> None:
    for t in net.transitions:
        tm = t.timing
        bad = None
        if tm.delay < 0:
            bad = f"negative delay {tm.delay}"
        elif tm.kind is TimingKind.EXPONENTIAL and not (
            math.isfinite(tm.mean) and 0 <= tm.mean <= MAX_MEAN
        ):
            bad = f"exponential mean {tm.mean!r} must be finite, >= 0 and <= 1e15"
        elif tm.kind is TimingKind.UNIFORM and not 0 <= tm.low <= tm.high:
            bad = f"uniform({tm.low}, {tm.high}) needs 0 <= low <= high"
        if bad is not None:
            raise SimulationError(f"transition {t.name}: {bad}", t.origin)


__all__ = [
    "DEFAULT_MAX_FIRINGS_PER_INSTANT",
    "MAX_TIME",
    "POLICIES",
    "RunResult",
    "Simulator",
]
