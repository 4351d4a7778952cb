"""The verifier as a list of passes (``pnl.compiler.analysis.verify.PASSES``): each pass reads only
the results of the passes before it, and the verdicts' typed details are what the JSON
says."""

from __future__ import annotations

from pathlib import Path

import pytest

import pnl
from pnl.build import NetBuilder
from pnl.compiler.analysis.verify import PASSES, Options, report, verify
from pnl.compiler.analysis.verify_context import Context, prepare
from pnl.compiler.analysis.verify_verdict import (
    HOLDS,
    DeadlockDetail,
    LivenessDetail,
    PumpSteps,
    UnboundedDetail,
    Verdict,
)
from pnl.ir import Net

MODELS = Path(__file__).resolve().parent.parent / "models"


def _one_shot() -> Net:
    b = NetBuilder("n")
    b.place("A", 1)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"B": 1})
    return b.build()


def _pump() -> Net:
    b = NetBuilder("pump")
    b.place("A", 1)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"A": 1, "B": 1})
    return b.build()


class _Recording(Context):
    """A context that records which result types each pass reads."""

    read: list[type]

    def get(self, kind: type) -> object:  # type: ignore[override]
        self.read.append(kind)
        return super().get(kind)


@pytest.mark.parametrize("options", [Options(), Options(deadlock_only=True)])
def test_each_pass_reads_only_earlier_results(options: Options) -> None:
    net = pnl.load(MODELS / "philosophers.pnl")
    ctx = prepare(net, options)
    rec = _Recording(**{f: getattr(ctx, f) for f in ctx.__dataclass_fields__})
    given: set[type] = set()
    for run in PASSES:
        rec.read = []
        result = run(rec)
        assert set(rec.read) <= given, run.__name__
        assert type(result) not in given, f"{run.__name__} gives a result type twice"
        given.add(type(result))
        rec.add(result)
    assert report(rec).to_json()["deadlock_free"] == verify(net, options).to_json()["deadlock_free"]


def test_a_pass_before_its_input_fails_loudly() -> None:
    ctx = prepare(_one_shot(), Options())
    with pytest.raises(KeyError):
        PASSES[-1](ctx)  # the properties read the exploration


def test_details_are_typed_and_written_in_order() -> None:
    r = verify(_one_shot())
    d = r.deadlock_free.detail
    assert isinstance(d, DeadlockDetail) and (d.dead_markings, d.marking) == (1, "{B: 1}")
    assert list(r.deadlock_free.to_json()) == [
        "status",
        "witness",
        "witness_steps",
        "marking",
        "dead_markings",
        "final_dead_markings",
    ]
    live = r.live.detail
    assert isinstance(live, LivenessDetail) and live.not_live == ("T",)
    assert r.live.to_json()["transitions"] == {"T": {"live": False, "quasi_live": True}}
    rest = {k: v for k, v in r.live.to_json().items() if k not in ("status", "witness")}
    assert r.live.extra == rest


def test_the_pump_of_an_unbounded_net() -> None:
    r = verify(_pump(), Options(max_states=500))
    d = r.bounded.detail
    assert r.bounded.status == "violated" and isinstance(d, UnboundedDetail)
    assert d.pump == PumpSteps(prefix=(), cycle=("T",), places=("B",))
    assert r.bounded.to_json()["pump"] == {"prefix": [], "cycle": ["T"], "places": ["B"]}
    assert d.unbounded_places == ("B",) and r.upper_bounds["B"] is None


def test_a_verdict_without_detail() -> None:
    assert Verdict(HOLDS).to_json() == {"status": "holds", "witness": None}
    assert Verdict(HOLDS).extra == {}
