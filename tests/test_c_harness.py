"""Helpers shared by the C back-end tests: build generated C, run it, run the interpreter.

Compiled programs are cached by a hash of their sources and flags for the
whole test session, so a net compiled once is run many times (seeds,
policies) without recompiling.
"""

from __future__ import annotations

import hashlib
import shutil
import subprocess
import tempfile
from collections.abc import Sequence
from pathlib import Path

import pytest

from pnl.compiler.c.c_driver import generate_driver
from pnl.compiler.c.cgen import generate_c
from pnl.ir import HostCall, HostRole, Net, Transition
from pnl.runtime.errors import SimulationError, ZenoError
from pnl.runtime.host import Host
from pnl.runtime.simulator import Simulator
from pnl.runtime.trace import MemoryTrace, dumps

ROOT = Path(__file__).resolve().parent.parent
STRICT = [
    "-std=c99",
    "-Wall",
    "-Wextra",
    "-Wpedantic",
    "-Werror",
    "-Wconversion",
    "-Wshadow",
    "-Wstrict-prototypes",
    "-Wmissing-prototypes",
]
ZENO_TEXT = "too many firings in one instant (zeno)"
_BUILD = Path(tempfile.mkdtemp(prefix="pnl-cgen-tests-"))
_CACHE: dict[str, Path] = {}

Schedule = Sequence[tuple[int, str, int, int]]


def need(tool: str) -> str:
    path = shutil.which(tool)
    if path is None:
        pytest.skip(f"{tool} is not installed")
    return path


def build(
    files: dict[str, str],
    main_c: str | None = None,
    cc: str = "gcc",
    flags: Sequence[str] = ("-O0",),
    libs: Sequence[str] = ("-lm",),
) -> Path:
    """Compile the generated ``files`` (plus an optional ``main_c`` text) into a program."""
    need(cc)
    h = hashlib.sha256()
    for name in sorted(files):
        h.update(name.encode() + b"\0" + files[name].encode() + b"\0")
    h.update((main_c or "").encode() + b"\0" + cc.encode() + " ".join(flags).encode())
    key = h.hexdigest()[:20]
    if key in _CACHE:
        return _CACHE[key]
    d = _BUILD / key
    d.mkdir(parents=True, exist_ok=True)
    for name, text in files.items():
        (d / name).write_text(text)
    sources = [str(d / n) for n in sorted(files) if n.endswith(".c")]
    if main_c is not None:
        (d / "main.c").write_text(main_c)
        sources.append(str(d / "main.c"))
    exe = d / "prog"
    cmd = [cc, *STRICT, *flags, "-I", str(d), *sources, "-o", str(exe), *libs]
    res = subprocess.run(cmd, capture_output=True, text=True)
    if res.returncode != 0:
        raise AssertionError(f"C compilation failed: {' '.join(cmd)}\n{res.stderr}")
    _CACHE[key] = exe
    return exe


def c_program(
    net: Net,
    schedule: Schedule = (),
    flags: Sequence[str] = ("-O0",),
    max_inflight: int = 4096,
    cc: str = "gcc",
    firing_code: str = "auto",
) -> Path:
    """The generated C of ``net`` with its trace-printing driver, compiled."""
    files = generate_c(net, max_inflight=max_inflight, firing_code=firing_code)
    main_c = generate_driver(net, schedule=schedule, max_inflight=max_inflight)
    return build(files, main_c, cc=cc, flags=flags)


def run_c(
    exe: Path, seed: int = 0, policy: str = "order", until: int = 10**6, max_firings: int = 500
) -> list[str]:
    res = subprocess.run(
        [str(exe), str(seed), policy, str(until), str(max_firings)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert res.returncode in (0, 3), res.stderr
    return res.stdout.splitlines()


class ProtocolHost(Host):
    """The driver's host protocol in Python (see :mod:`pnl.compiler.c.c_driver`)."""

    def __init__(self, schedule: Schedule) -> None:
        self.schedule = list(schedule)
        self.next = 0

    def attach(self, sim: Simulator) -> None:
        super().attach(sim)
        for t in sorted({e[0] for e in self.schedule if e[0] > 0}):
            sim.wake_at(t)

    def guard(self, call: HostCall, transition: Transition) -> bool:
        assert self.sim is not None
        k = call.args[0] if call.args and isinstance(call.args[0], int) else 0
        return (self.sim.firings + k) % 2 == 0

    def action(self, call: HostCall, transition: Transition) -> None:
        assert self.sim is not None
        if not call.args or not isinstance(call.args[0], int):
            return
        p = call.args[0]
        if 0 <= p < len(self.sim.net.places) and self.sim.net.places[p].host is HostRole.INPUT:
            self._inject(p, 1)

    def _inject(self, p: int, n: int) -> None:
        """Inject unless the place's capacity would be exceeded (C: ``E_CAPACITY``)."""
        assert self.sim is not None
        cap = self.sim.net.places[p].capacity
        if cap is None or self.sim.tokens(p) + n <= cap:
            self.sim.inject(p, n)

    def on_instant(self, now: int) -> None:
        assert self.sim is not None
        while self.next < len(self.schedule) and self.schedule[self.next][0] <= now:
            _, what, place, count = self.schedule[self.next]
            if what == "take":
                self.sim.take(place, count)
            else:
                self._inject(place, count)
            self.next += 1


def run_py(
    net: Net,
    seed: int = 0,
    policy: str = "order",
    until: int = 10**6,
    max_firings: int = 500,
    schedule: Schedule = (),
) -> list[str]:
    """The interpreter's trace lines for the same scenario as :func:`run_c`."""
    trace = MemoryTrace()
    host = ProtocolHost(schedule) if (net.has_host or schedule) else None
    try:
        sim = Simulator(net, host=host, seed=seed, policy=policy, trace=trace)
        sim.run(until=until, max_firings=max_firings)
    except ZenoError:
        return [dumps(r) for r in trace.records] + [f'{{"event":"error","status":"{ZENO_TEXT}"}}']
    except SimulationError as err:
        return [dumps(r) for r in trace.records] + [f"python error: {err}"]
    return [dumps(r) for r in trace.records]
