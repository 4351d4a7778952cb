"""The C generator and the compiled-IR target: view, determinism, golden files, CLI.

Golden files live in ``tests/golden/c/<model>/``; regenerate them with
``pytest tests/test_cgen.py --update-goldens`` after an intended change.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from test_c_harness import ROOT

import pnl
from pnl.build import NetBuilder
from pnl.cli import main
from pnl.compiler.c.c_fire import CChange
from pnl.compiler.c.c_text import c_string
from pnl.compiler.c.cgen import SUPPORT_FILES as SUPPORT
from pnl.compiler.c.cgen import generate_c
from pnl.compiler.c.cview import build_view, uint_type
from pnl.frontend import is_library
from pnl.ir import HostCall, HostRole, Net, Timing, TimingKind
from pnl.irjson import net_to_json
from pnl.irjson_read import load_net_json, loads_net_json
from pnl.runtime.simulator import Simulator
from pnl.runtime.trace import MemoryTrace

GOLDEN = ROOT / "tests" / "golden" / "c"
GOLDEN_MODELS = ["producer_consumer", "mutex_inhibitor"]
MODELS = [p for p in sorted((ROOT / "models").rglob("*.pnl")) if not is_library(p)]


# ---------------------------------------------------------------- the view


def test_names_are_unique_c_identifiers() -> None:
    b = NetBuilder("Names")
    b.place("a.b")
    b.place("a__b")  # collides with a.b once dots become "__"
    b.place("x")
    b.place("X")  # collides in upper case
    b.transition("go-now", pre={"x": 1})
    v = build_view(b.build())
    enums = [p.enum for p in v.places]
    assert len(set(enums)) == 4
    assert all(e.replace("_", "").isalnum() for e in enums)
    assert v.transitions[0].enum == "NAMES_TRANS_GO_NOW"


def test_widths_follow_bounds_then_capacities_then_default() -> None:
    b = NetBuilder("w")
    b.place("A", 1, capacity=3)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"B": 300})
    net = b.build()
    assert build_view(net).token_type == "uint16_t"  # B has no bound: default
    assert build_view(net, bounds=[1, 300]).token_type == "uint16_t"
    assert build_view(net, bounds=[1, 200]).token_type == "uint8_t"
    assert build_view(net, bounds=[1, 70000]).token_type == "uint32_t"
    assert build_view(net).weight_type == "uint16_t"
    assert uint_type(255) == "uint8_t"


def test_hook_misuse_is_a_diagnostic() -> None:
    b = NetBuilder("h")
    b.place("A", 1)
    b.transition("T", pre={"A": 1}, guard=HostCall("f", (1,)))
    b.transition("U", pre={"A": 1}, action=HostCall("f", (1,)))
    with pytest.raises(pnl.PnlError, match="used as a action here and as a guard"):
        build_view(b.build())
    b = NetBuilder("h")
    b.place("A", 1)
    b.transition("T", pre={"A": 1}, action=HostCall("f", (1,)))
    b.transition("U", pre={"A": 1}, action=HostCall("f", ("x", 2)))
    with pytest.raises(pnl.PnlError, match="is called with"):
        build_view(b.build())


def test_string_arguments_and_bad_prefix() -> None:
    b = NetBuilder("s")
    b.place("A", 1)
    b.transition("T", pre={"A": 1}, action=HostCall("say", ('he said "hi"?',)))
    v = build_view(b.build())
    assert v.hooks[0].signature == "void (*say)(void *user, const char *a0)"
    assert v.transitions[0].action_call_args == 'h->user, "he said \\"hi\\"\\077"'
    assert c_string("a\nb") == '"a\\012b"'
    with pytest.raises(pnl.PnlError, match="not a valid C identifier"):
        build_view(b.build(), prefix="int")


def test_every_place_and_transition_has_its_source_line() -> None:
    net = pnl.load(str(ROOT / "models" / "producer_consumer.pnl"))
    files = generate_c(net)
    c = files["producer_consumer.c"]
    h = files["producer_consumer.h"]
    for p in net.places:
        assert f"{p.name} (producer_consumer.pnl:{p.origin.line}" in h
        assert f"{p.name} (producer_consumer.pnl:{p.origin.line}" in c
    for t in net.transitions:
        assert f"{t.name} (producer_consumer.pnl:{t.origin.line})" in h


# ---------------------------------------------------------------- determinism, goldens


def test_generation_is_deterministic(tmp_path: Path) -> None:
    path = ROOT / "models" / "pcb_assembly.pnl"
    a = generate_c(pnl.load(str(path)))
    cwd = os.getcwd()
    try:
        os.chdir(path.parent)  # another spelling of the path must not matter
        b = generate_c(pnl.load(path.name))
    finally:
        os.chdir(cwd)
    assert a == b
    for text in a.values():
        assert "/work" not in text and str(ROOT) not in text


def hooked_net() -> Net:
    """A small net using every feature of the generator (stable: built here, not parsed)."""
    b = NetBuilder("Hooked")
    b.place("IN", host=HostRole.INPUT, capacity=4)
    b.place("arm.BUSY", 1)
    b.place("OUT", host=HostRole.OUTPUT, capacity=2)
    b.place("STOP")
    b.transition(
        "arm.GO",
        pre={"IN": 1, "arm.BUSY": 1},
        post={"OUT": 1, "arm.BUSY": 1},
        inhibit={"STOP": 1},
        read={"IN": 1},
        timing=Timing(TimingKind.EXPONENTIAL, delay=2, mean=1.5),
        guard=HostCall("ready", (1,)),
        action=HostCall("say", ("go",)),
        priority=2,
    )
    b.transition(
        "FLUSH",
        pre={"OUT": 2},
        timing=Timing(TimingKind.UNIFORM, low=1, high=3),
        action=HostCall("flush"),
    )
    return b.build()


@pytest.mark.parametrize("model", [*GOLDEN_MODELS, "hooked", "hooked_tables"])
def test_golden_files(model: str, golden) -> None:  # type: ignore[no-untyped-def]
    if model.startswith("hooked"):
        net = hooked_net()
    else:
        net = pnl.load(str(ROOT / "models" / f"{model}.pnl"))
    code = "tables" if model.endswith("_tables") else "auto"
    files = {n: t for n, t in generate_c(net, firing_code=code).items() if n not in SUPPORT}
    for name, text in files.items():
        golden(GOLDEN / model / name, text)


# ---------------------------------------------------------------- compiled IR


@pytest.mark.parametrize("path", MODELS, ids=[p.name for p in MODELS])
def test_compiled_ir_round_trips_and_runs_alike(path: Path, tmp_path: Path) -> None:
    net = pnl.load(str(path))
    out = tmp_path / "net.json"
    assert main(["compile", str(path), "--target", "runtime", "-o", str(out)]) == 0
    back = load_net_json(out)
    assert back == net
    assert net_to_json(back) == out.read_text()
    if not net.has_host:
        traces = []
        for n in (net, back):
            tr = MemoryTrace()
            Simulator(n, seed=3, policy="random", trace=tr).run(until=200, max_firings=300)
            traces.append(tr.records)
        assert traces[0] == traces[1]


def test_compiled_ir_errors_are_diagnostics(tmp_path: Path) -> None:
    with pytest.raises(pnl.PnlError, match="invalid JSON"):
        loads_net_json("{", "x.json")
    with pytest.raises(pnl.PnlError, match="not a compiled pnl IR"):
        loads_net_json('{"format": "other"}', "x.json")
    bad = {
        "format": "pnl-ir",
        "version": 1,
        "name": "n",
        "places": [{"name": "A"}],
        "transitions": [{"name": "T", "pre": [[5, 1]]}],
    }
    with pytest.raises(pnl.PnlError, match="place index 5"):
        loads_net_json(json.dumps(bad), "x.json")
    with pytest.raises(pnl.PnlError, match="cannot read"):
        load_net_json(tmp_path / "missing.json")


def test_compiled_ir_keeps_everything() -> None:
    b = NetBuilder("all")
    b.place("a.IN", host=HostRole.INPUT, capacity=2)
    b.place("OUT", 1, host=HostRole.OUTPUT)
    b.transition(
        "x.T",
        pre={"a.IN": 1},
        post={"OUT": 2},
        inhibit={"OUT": 5},
        read={"a.IN": 1},
        timing=Timing(TimingKind.EXPONENTIAL, 2, 0.1 + 0.2),
        priority=-3,
        guard=HostCall("g", (1, "s")),
        action=HostCall("a"),
    )
    b.transition("U", timing=Timing(TimingKind.UNIFORM, low=1, high=9))
    net = b.build()
    assert loads_net_json(net_to_json(net)) == net


# ---------------------------------------------------------------- CLI


def test_cli_compile_c(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    model = str(ROOT / "models" / "producer_consumer.pnl")
    assert main(["compile", model, "-o", str(tmp_path / "a"), "--driver"]) == 0
    names = sorted(p.name for p in (tmp_path / "a").iterdir())
    assert names == [
        "pnl_prng.h",
        "pnl_rt.h",
        "producer_consumer.c",
        "producer_consumer.h",
        "producer_consumer_driver.c",
    ]
    assert main(["compile", model, "-o", str(tmp_path / "b"), "--prefix", "pc"]) == 0
    h = (tmp_path / "b" / "pc.h").read_text()
    assert "int pc_init(pc_t *net" in h and "PC_PLACE_BUFFER" in h
    assert "uint8_t pc_tokens_t" in h  # bounds proved by pnlc verify: at most 6 tokens
    assert main(["compile", model, "-o", str(tmp_path / "c"), "--widths", "declared"]) == 0
    assert (
        "uint16_t producer_consumer_tokens_t"
        in (tmp_path / "c" / "producer_consumer.h").read_text()
    )
    assert "wrote" in capsys.readouterr().out


def _chain(n: int) -> Net:
    b = NetBuilder("chain")
    for i in range(n + 1):
        b.place(f"P{i}", 1 if i == 0 else 0)
    for i in range(n):
        b.transition(f"T{i}", pre={f"P{i}": 1}, post={f"P{i + 1}": 1})
    return b.build()


_ONE_TICK = Timing(TimingKind.FIXED, delay=1)  # consumed at the start, produced at the end


def _mixed(n: int) -> Net:
    """n transitions of n different shapes (each takes i + 1 tokens and gives them back
    when its delay is over)."""
    b = NetBuilder("mixed")
    b.place("A", 1)
    for i in range(n):
        b.transition(f"T{i}", pre={"A": i + 1}, post={"A": i + 1}, timing=_ONE_TICK)
    return b.build()


def test_firing_code_choice() -> None:
    """auto: inline for small nets, one function a shape for large regular ones, the table
    walk for large irregular ones."""
    from pnl.compiler.c.cview import INLINE_MAX_TRANSITIONS, SHAPED_MAX_FUNCTIONS

    small, large = _chain(INLINE_MAX_TRANSITIONS), _chain(INLINE_MAX_TRANSITIONS + 1)
    assert build_view(small).firing_mode == "inline"
    v = build_view(large)
    # one shape for the chain, one for its last transition (which enables nothing)
    assert v.firing_mode == "shaped" and len(v.fire_functions) == 2
    assert len(v.param_start) == len(large.transitions) + 1
    assert build_view(_mixed(SHAPED_MAX_FUNCTIONS + 1)).firing_mode == "tables"
    assert build_view(large, firing_code="inline").firing_mode == "inline"
    assert build_view(small, firing_code="tables").firing_mode == "tables"
    c_inline = generate_c(small)["chain.c"]
    c_shaped = generate_c(small, firing_code="shaped")["chain.c"]
    c_tables = generate_c(small, firing_code="tables")["chain.c"]
    assert "static int chain_start_0(chain_t *s)" in c_inline
    shaped_sig = "static int chain_start_s0(chain_t *s, const uint32_t *restrict P, uint32_t r)"
    assert shaped_sig in c_shaped
    assert "chain_start_s2" not in c_shaped and "chain_params[" in c_shaped
    assert "chain_start_0" not in c_tables and "chain_post_start" in c_tables
    with pytest.raises(pnl.PnlError, match="firing code 'fast'"):
        build_view(small, firing_code="fast")


def test_shaped_parameters_are_laid_out_by_rank() -> None:
    """select returns a rank and the firings in flight hold it, so the function tables and
    the parameter blocks are in rank order; blocks of one length are found by arithmetic."""
    b = NetBuilder("ring")
    n = 6
    for i in range(n):
        b.place(f"P{i}", 1 if i % 2 == 0 else 0)
    for i in range(n):  # priority i: rank n - 1 - i
        b.transition(
            f"T{i}",
            pre={f"P{i}": 1},
            post={f"P{(i + 1) % n}": 1},
            timing=Timing(TimingKind.FIXED, delay=2),
            priority=i,
        )
    v = build_view(b.build(), firing_code="shaped")
    assert v.by_rank[:n] == tuple(range(n - 1, -1, -1))
    stride = v.param_stride
    assert stride > 0 and len(v.params) == n * stride
    # P[0] is the transition's index; the rank is the functions' argument r, not a parameter
    assert [v.params[r * stride] for r in range(n)] == list(v.by_rank[:n])
    c = generate_c(b.build(), firing_code="shaped")["ring.c"]
    assert f"(&ring_params[(r) * {stride}U])" in c and "ring_param_start[" not in c
    assert "pnl_rt_cal_push(s, finish, seq, r);" in c
    # the transition's own bit comes from r too; one shape is called directly, no table
    assert "pnl_rt_off(s, 0U, ((uint32_t)1U << (r & 31U)));" in c
    assert "return ring_start_s0(s, RING_PARAMS(r), r);" in c and "ring_start_fn" not in c
    # two shapes with blocks of different lengths: the blocks are found through a table
    chain = build_view(_chain(4), firing_code="shaped")
    assert chain.param_stride == 0 and len(chain.param_start) == 5
    assert "chain_param_start[r]" in generate_c(_chain(4), firing_code="shaped")["chain.c"]


def _crowded(name: str, n_shared: int) -> Net:
    """As many transitions as the straight-line code takes conditions on a place, each
    taking and giving back a token of every one of ``n_shared`` shared places and its own
    weight of its own place (weights are part of a shape: each transition its own)."""
    from pnl.compiler.c.c_fire import MAX_INLINE_DEPENDENTS

    b = NetBuilder(name)
    shared = {f"S{k}": 1 for k in range(n_shared)}
    for k in range(n_shared):
        b.place(f"S{k}", 1)
    for i in range(MAX_INLINE_DEPENDENTS):
        b.place(f"A{i}", i + 1)
        b.transition(
            f"T{i}",
            pre={**shared, f"A{i}": i + 1},
            post={**shared, f"A{i}": i + 1},
            timing=_ONE_TICK,
        )
    return b.build()


def test_auto_does_not_inline_code_that_grows_too_big() -> None:
    """Few transitions, but each production re-checks many transitions with long tests
    (as many on each shared place as the straight-line code takes before the table walk)."""
    from pnl.compiler.c.c_fire import MAX_INLINE_DEPENDENTS, code_weight
    from pnl.compiler.c.cview import MAX_CODE_WEIGHT

    net = _crowded("heavy", 40)
    inline = build_view(net, firing_code="inline")
    assert sum(code_weight(fn.f) for fn in inline.fire_functions) > MAX_CODE_WEIGHT
    assert not any(
        ch.walks
        for fn in inline.fire_functions
        for ch in (*fn.f.consume, *fn.f.produce_now, *fn.f.produce_end)
    )
    shaped = build_view(net, firing_code="shaped")  # each its own shape: no smaller
    assert len(shaped.fire_functions) == MAX_INLINE_DEPENDENTS
    assert sum(code_weight(fn.f) for fn in shaped.fire_functions) > MAX_CODE_WEIGHT
    assert build_view(net).firing_mode == "tables"


def test_auto_falls_back_to_the_walk_for_crowded_places() -> None:
    """Shaped code too big with straight-line tests for the 16 conditions on each shared
    place: ``auto`` retries with the table walk from 8 conditions on, and keeps shaped code
    (smaller, one walk call a change of a shared place) rather than the walk for all."""
    from pnl.compiler.c.c_fire import FEW_INLINE_DEPENDENTS, MAX_INLINE_DEPENDENTS, code_weight
    from pnl.compiler.c.cview import MAX_CODE_WEIGHT

    net = _crowded("crowd", 10)
    assert FEW_INLINE_DEPENDENTS < MAX_INLINE_DEPENDENTS
    shaped = build_view(net, firing_code="shaped")  # straight-line tests: too heavy
    assert sum(code_weight(fn.f) for fn in shaped.fire_functions) > MAX_CODE_WEIGHT
    auto = build_view(net)
    assert auto.firing_mode == "shaped"
    assert sum(code_weight(fn.f) for fn in auto.fire_functions) <= MAX_CODE_WEIGHT
    for fn in auto.fire_functions:  # the 10 shared places walked, the own place tested
        for changes in (fn.f.consume, fn.f.produce_end):
            assert [(len(ch.walks), len(ch.crossings)) for ch in changes] == [(1, 0)] * 10 + [
                (0, 1)
            ]
    text = generate_c(net)["crowd.c"]
    assert "pnl_rt_fell(s, " in text and "pnl_rt_rose(s, " in text


def test_shaped_code_merges_transitions_that_differ_in_where_they_stand() -> None:
    """Transitions that each re-check all the others after changing the shared places
    (straight-line tests, no table walk): the own bit is written from the rank r, and the
    own re-check comes first, so the order of the dependents (where each transition
    stands among them) does not split shapes."""
    from pnl.compiler.c.c_fire import MAX_INLINE_DEPENDENTS

    b = NetBuilder("heavy")
    shared = {f"S{k}": 1 for k in range(10)}
    for k in range(10):
        b.place(f"S{k}", 1)
    for i in range(MAX_INLINE_DEPENDENTS):
        b.place(f"A{i}", 1)
        b.transition(
            f"T{i}", pre={**shared, f"A{i}": 1}, post={**shared, f"A{i}": 1}, timing=_ONE_TICK
        )
    net = b.build()
    v = build_view(net, firing_code="shaped")
    assert len(v.fire_functions) == 1
    c = generate_c(net, firing_code="shaped")["heavy.c"]
    assert "return heavy_start_s0(s, HEAVY_PARAMS(r), r);" in c


def test_inline_code_tests_only_the_thresholds_a_change_crosses() -> None:
    """After a change by w of m[p], one test for each threshold k of a condition on p
    (crossed: the new value is in k .. k+w-1 going up, k-w .. k-1 going down); behind it
    the counts of the transitions with two or more conditions, and the bits of those
    with one."""
    b = NetBuilder("dir")
    b.place("A", 2)
    b.place("B")
    b.transition("T", pre={"A": 1}, post={"B": 1})  # one condition: no count
    b.transition("U", pre={"B": 2, "A": 1})
    b.transition("V", pre={"B": 1}, inhibit={"B": 3})
    b.transition("X", post={"B": 2})
    b.transition("Y", pre={"B": 2})
    f = [fn.f for fn in build_view(b.build()).fire_functions]

    def tests(changes: tuple[CChange, ...]) -> dict[str, list[tuple[str, bool]]]:
        (change,) = changes
        return {
            x.cond: [(n.rank, n.sat) for n in x.counts]
            + [(f"bit {b.transition}", True) for b in x.on]
            + [(f"bit {b.transition}", False) for b in x.off]
            for x in change.crossings
        }

    assert tests(f[0].consume) == {"(uint32_t)s->m[0U] < 1U": [("1U", False), ("bit 0", False)]}
    assert tests(f[0].produce_now) == {
        "(uint32_t)s->m[1U] == 2U": [("1U", True), ("bit 4", True)],
        "(uint32_t)s->m[1U] == 1U": [("2U", True)],
        "(uint32_t)s->m[1U] == 3U": [("2U", False)],
    }
    assert tests(f[3].produce_now) == {
        "((uint32_t)s->m[1U] - 2U) < 2U": [("1U", True), ("bit 4", True)],
        "((uint32_t)s->m[1U] - 1U) < 2U": [("2U", True)],
        "((uint32_t)s->m[1U] - 3U) < 2U": [("2U", False)],
    }
    assert tests(f[4].consume) == {
        "(uint32_t)s->m[1U] < 2U": [("1U", False), ("bit 4", False)],
        "(uint32_t)s->m[1U] < 1U": [("2U", False)],
        "(2U - (uint32_t)s->m[1U]) < 2U": [("2U", True)],
    }


def test_zero_time_code_makes_only_the_net_change() -> None:
    """An immediate transition without an action consumes and produces in one go: a place
    it gives back what it took from is not touched; with an action (which may look at the
    marking) or a delay, it is consumed and produced apart."""
    b = NetBuilder("loop")
    b.place("A", 2)
    b.place("B", 1)
    b.transition("T", pre={"A": 2, "B": 1}, post={"A": 1, "B": 1})
    b.transition("U", pre={"B": 1}, post={"B": 1}, action=HostCall("act", ()))
    b.transition("V", pre={"B": 1}, post={"B": 1}, timing=_ONE_TICK)
    f = [fn.f for fn in build_view(b.build()).fire_functions]
    assert [(c.place, c.weight) for c in f[0].consume] == [("0U", 1)] and not f[0].produce_now
    assert [c.place for c in f[1].consume] == ["1U"] and [c.place for c in f[1].produce_now] == [
        "1U"
    ]
    assert [c.place for c in f[2].consume] == ["1U"] and [c.place for c in f[2].produce_end] == [
        "1U"
    ]
    tables = generate_c(b.build(), firing_code="tables")["loop.c"]
    # pre arcs: T takes 1 from A (its net change), U and V take 1 from B
    assert "static const uint8_t loop_pre_place[3] = {\n    0, 1, 1\n};" in tables


def test_cli_compile_firing_code(tmp_path: Path) -> None:
    model = str(ROOT / "models" / "producer_consumer.pnl")
    for code in ("inline", "shaped", "tables"):
        assert main(["compile", model, "-o", str(tmp_path / code), "--firing-code", code]) == 0
    inline = (tmp_path / "inline" / "producer_consumer.c").read_text()
    tables = (tmp_path / "tables" / "producer_consumer.c").read_text()
    assert "producer_consumer_start_1(" in inline and "producer_consumer_start_1(" not in tables
    with pytest.raises(SystemExit):
        main(["compile", model, "--firing-code", "fast"])


def test_cli_compile_reads_pnml(tmp_path: Path) -> None:
    model = str(ROOT / "models" / "mutex_inhibitor.pnl")
    pnml = tmp_path / "m.pnml"
    assert main(["export", model, "-o", str(pnml)]) == 0
    assert main(["compile", str(pnml), "-o", str(tmp_path / "c"), "--prefix", "m"]) == 0
    assert "int m_init(m_t *net" in (tmp_path / "c" / "m.h").read_text()


def test_cli_compile_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    model = str(ROOT / "models" / "producer_consumer.pnl")
    assert main(["compile", str(tmp_path / "nope.pnl")]) == 2
    assert main(["compile", model, "--prefix", "9lives", "-o", str(tmp_path)]) == 2
    (tmp_path / "file").write_text("x")
    assert main(["compile", model, "-o", str(tmp_path / "file")]) == 2
    assert main(["compile", model, "--max-inflight", "0", "-o", str(tmp_path)]) == 2
    with pytest.raises(SystemExit) as exc:
        main(["compile", model, "--target", "fortran"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "not a valid C identifier" in err and "is not a directory" in err
    assert "Traceback" not in err


def test_cli_compile_survives_a_failing_bound_analysis(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import pnl.compiler.c.c_bounds as c_bounds

    def broken(*_args: object) -> list[int | None]:
        raise RuntimeError("boom")

    monkeypatch.setattr(c_bounds, "proved_bounds", broken)
    model = str(ROOT / "models" / "producer_consumer.pnl")
    assert main(["compile", model, "-o", str(tmp_path)]) == 0
    assert "warning: the bound analysis failed (RuntimeError: boom)" in capsys.readouterr().err
    assert "uint16_t producer_consumer_tokens_t" in (tmp_path / "producer_consumer.h").read_text()


def test_compiled_ir_loads_without_the_parser(tmp_path: Path) -> None:
    """The runtime side imports neither Lark nor the front end to load and run the IR."""
    import subprocess
    import sys

    out = tmp_path / "pc.json"
    assert (
        main(
            [
                "compile",
                str(ROOT / "models" / "producer_consumer.pnl"),
                "--target",
                "runtime",
                "-o",
                str(out),
            ]
        )
        == 0
    )
    code = (
        "import sys\n"
        "from pnl.irjson_read import load_net_json\n"
        "from pnl.runtime.simulator import Simulator\n"
        f"net = load_net_json({str(out)!r})\n"
        "r = Simulator(net).run(until=50)\n"
        "bad = [m for m in sys.modules if m == 'lark' or m.startswith(('lark.', 'pnl.parser',"
        " 'pnl.frontend', 'pnl.elaborate', 'pnl.resolve'))]\n"
        "print(r.firings > 0, bad)\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.stdout.strip() == "True []", res.stdout + res.stderr


def test_one_word_with_priorities_draws_from_the_first_ones_class() -> None:
    """No guards and one bitmap word: select draws from the bits (draw_bits) also under
    several priorities, masked by the class of the first enabled rank."""
    view = build_view(pnl.load(str(ROOT / "models" / "mutex_inhibitor.pnl")))
    assert view.draw_bits and view.draw_classes
    # ranks: ENTER_A (priority 2), ENTER_B (1), then the four of priority 0
    assert view.class_mask == (0x1, 0x2, 0x3C, 0x3C, 0x3C, 0x3C)
    code = generate_c(pnl.load(str(ROOT / "models" / "mutex_inhibitor.pnl")))
    assert "tied[" not in next(v for k, v in code.items() if k.endswith(".c"))
