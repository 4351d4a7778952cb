"""pnl.runtime: the timed interpreter of the Net IR, its clock, PRNG and traces.

Never imports :mod:`pnl.compiler` nor the parser.  The semantics, the PRNG
and the trace format are specified in ``docs/runtime.md``.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("once"); b.place("A", initial=1); b.place("B")
0
1
>>> b.transition("T", pre={"A": 1}, post={"B": 1})
0
>>> sim = Simulator(b.build())
>>> sim.run().reason, sim.marking
('quiescent', (0, 1))
"""

from __future__ import annotations

from pnl.runtime.errors import (
    CapacityError,
    HostError,
    ReentrancyError,
    SimulationError,
    ZenoError,
)
from pnl.runtime.host import Host, host_connections
from pnl.runtime.prng import Prng
from pnl.runtime.replay import ReplayResult, load_witness, parse_witness, replay_witness
from pnl.runtime.simulator import (
    DEFAULT_MAX_FIRINGS_PER_INSTANT,
    POLICIES,
    RunResult,
    Simulator,
)
from pnl.runtime.stats import Stats
from pnl.runtime.trace import JsonlTrace, MemoryTrace, TraceSink, dumps

__all__ = [
    "CapacityError",
    "DEFAULT_MAX_FIRINGS_PER_INSTANT",
    "POLICIES",
    "Host",
    "HostError",
    "JsonlTrace",
    "MemoryTrace",
    "Prng",
    "ReentrancyError",
    "ReplayResult",
    "RunResult",
    "SimulationError",
    "Simulator",
    "Stats",
    "TraceSink",
    "ZenoError",
    "dumps",
    "host_connections",
    "load_witness",
    "parse_witness",
    "replay_witness",
]
