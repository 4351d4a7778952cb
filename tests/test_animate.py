"""``pnlc animate``: the steps rebuilt from traces, and the page in a real browser.

The browser tests open pages made from real runs (the PCB controller with a small host,
the dining philosophers) in headless Chromium (Debian's ``chromium``, driven by Playwright
with that executable) and compare every place's ``data-tokens`` after ``pnl.goto(k)``
with the interpreter's own marking after event ``k``, captured while it ran.  They skip
only when Playwright or the ``chromium`` binary is missing (``.ci/setup`` installs both).
"""

from __future__ import annotations

import json
import random
import shutil
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

import pnl
from pnl.cli import main
from pnl.compiler.pages.animate import page_data
from pnl.compiler.pages.trace_states import load_timeline, timeline
from pnl.diagnostics import PnlError
from pnl.ir import HostCall, Net, Transition
from pnl.runtime import Host, JsonlTrace, Simulator

ROOT = Path(__file__).resolve().parent.parent


# ------------------------------------------------------------------ runs to animate


class Recorder:
    """A trace sink writing the JSON Lines file and, per event, the interpreter's
    marking and enabled set at that moment (``None`` inside a host action: the action's
    records come before its transition's ``start`` record, see docs/runtime.md)."""

    def __init__(self, path: Path) -> None:
        self.jsonl = JsonlTrace(path)
        self.sim: Simulator | None = None
        self.host: PcbHost | None = None
        self.states: list[tuple[tuple[int, ...], list[str]] | None] = []

    def write(self, record: dict[str, Any]) -> None:
        self.jsonl.write(record)
        if record["event"] == "begin":
            return
        assert self.sim is not None
        if self.host is not None and self.host.in_action:
            self.states.append(None)
        else:
            self.states.append((self.sim.marking, self.sim.enabled()))

    def close(self) -> None:
        self.jsonl.close()


class PcbHost(Host):
    """The PCB controller's computer, reduced: ``records`` components per board."""

    def __init__(self, records: int) -> None:
        self.records = records
        self.left = records
        self.in_action = False

    def action(self, call: HostCall, transition: Transition) -> None:
        self.in_action = True
        try:
            if call.name == "read_record":
                self.left -= 1
                if self.left == 0:
                    assert self.sim is not None
                    self.sim.inject("END_OF_FILE")
            elif call.name == "reset_file_pointer":
                self.left = self.records
            elif call.name not in ("move_to_target", "eject_pcb", "feed_pcb"):
                super().action(call, transition)
        finally:
            self.in_action = False


def record_run(
    net: Net, path: Path, host: PcbHost | None = None, **run: Any
) -> list[tuple[tuple[int, ...], list[str]] | None]:
    rec = Recorder(path)
    sim = Simulator(net, host=host, seed=3, policy="order" if host is None else "random", trace=rec)
    rec.sim, rec.host = sim, host
    sim.run(**run)
    rec.close()
    return rec.states


def fold_trace(net: Net, path: Path) -> list[tuple[int, ...]]:
    """The marking after each event, by plain arithmetic over the trace's records."""
    m = list(net.initial_marking())
    out = [tuple(m)]
    lines = path.read_text().splitlines()
    for line in lines[1:]:
        r = json.loads(line)
        for key, sign in (("consumed", -1), ("produced", 1)):
            for name, w in r.get(key, {}).items():
                m[net.place_index(name)] += sign * w
        if r["event"] in ("inject", "take"):
            m[net.place_index(r["place"])] += r["tokens"] * (1 if r["event"] == "inject" else -1)
        out.append(tuple(m))
    return out


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, Any]]:
    """Two real runs with their pages, made by the CLI."""
    out = tmp_path_factory.mktemp("animate")
    made: dict[str, dict[str, Any]] = {}
    cases = {
        "pcb": ("models/pcb_assembly.pnl", PcbHost(4), {"until": 400}),
        "philosophers": ("models/philosophers.pnl", None, {"max_firings": 300}),
    }
    for name, (model, host, run) in cases.items():
        net = pnl.load(ROOT / model)
        trace = out / f"{name}.jsonl"
        states = record_run(net, trace, host, **run)
        html = out / f"{name}.html"
        assert main(["animate", str(trace), "--model", str(ROOT / model), "-o", str(html)]) == 0
        made[name] = {"net": net, "trace": trace, "html": html, "states": states}
    return made


# ------------------------------------------------------------------ the steps, in Python


def test_timeline_equals_the_interpreter(runs: dict[str, dict[str, Any]]) -> None:
    for run in runs.values():
        net, states = run["net"], run["states"]
        tl = load_timeline(net, run["trace"], every=16)
        folded = fold_trace(net, run["trace"])
        assert tl.steps == len(states) == len(folded) - 1
        checked = 0
        for k in range(tl.steps + 1):
            assert tl.marking(k) == folded[k]
            state = states[k - 1] if k else (net.initial_marking(), None)
            if state is None:
                continue
            assert tl.marking(k) == state[0]
            if state[1] is not None:
                assert [net.transitions[t].name for t in tl.enabled(k)] == state[1]
            checked += 1
        assert checked > tl.steps // 2


def test_pcb_run_has_host_events_and_flights(runs: dict[str, dict[str, Any]]) -> None:
    tl = load_timeline(runs["pcb"]["net"], runs["pcb"]["trace"])
    kinds = {e.kind for e in tl.events}
    assert {0, 1, 2, 3, 5} <= kinds  # fire, start, end, inject, stop
    assert any(tl.in_flight(k) for k in range(tl.steps))


def test_page_data_snapshots(runs: dict[str, dict[str, Any]]) -> None:
    net = runs["philosophers"]["net"]
    tl = load_timeline(net, runs["philosophers"]["trace"], every=8)
    data = page_data(tl)
    assert data["n"] == tl.steps and len(data["snaps"]) == tl.steps // 8 + 1
    assert data["snaps"][3]["m"] == list(tl.marking(24))
    assert len(data["dmo"]) == len(data["deo"]) == tl.steps + 1


def _trace(tmp_path: Path, lines: list[str]) -> Path:
    path = tmp_path / "t.jsonl"
    path.write_text("".join(line + "\n" for line in lines))
    return path


NET = "net N { place A = 1, B; transition T: A -> B delay 2; }"
BEGIN = '{"event":"begin","net":"N","seed":0,"policy":"order"}'


def test_a_trace_of_another_run_is_an_error_at_its_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    model = tmp_path / "m.pnl"
    model.write_text(NET)
    bad = _trace(
        tmp_path,
        [
            BEGIN,
            '{"time":0,"event":"fire","seq":0,"transition":"T","consumed":{"A":1},'
            '"produced":{"B":1}}',
            '{"time":0,"event":"end","seq":0,"transition":"T","produced":{"B":1}}',
        ],
    )
    code = main(["animate", str(bad), "--model", str(model), "-o", str(tmp_path / "x.html")])
    err = capsys.readouterr().err
    assert code == 2 and not (tmp_path / "x.html").exists()
    assert f"{bad}:3:1: error: event 2: firing 0 of T ends but was not started" in err
    assert "Traceback" not in err


def test_cli_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    model = tmp_path / "m.pnl"
    model.write_text(NET)
    trace = _trace(tmp_path, [BEGIN])
    missing = tmp_path / "none.jsonl"
    unwritable = tmp_path / "file" / "x.html"
    (tmp_path / "file").write_text("")
    for args, message in [
        ([str(missing)], "none.jsonl:0:0: error: cannot read the trace"),
        ([str(trace), "--every", "0"], "--every must be at least 1"),
        ([str(trace), "-o", str(unwritable)], "pnlc animate: error: cannot write"),
    ]:
        out = ["-o", str(tmp_path / "x.html")] if "-o" not in args else []
        assert main(["animate", *args, "--model", str(model), *out]) == 2
        err = capsys.readouterr().err
        assert message in err and "Traceback" not in err


def test_trace_errors(tmp_path: Path) -> None:
    net = pnl.loads(NET, "m.pnl")
    cases = {
        "not JSON": [BEGIN, "{oops"],
        "unknown transition": [BEGIN, '{"time":0,"event":"fire","seq":0,"transition":"X"}'],
        "would hold -1 tokens": [
            BEGIN,
            '{"time":0,"event":"take","place":"B","tokens":1}',
        ],
        "but the net's arcs are": [
            BEGIN,
            '{"time":0,"event":"start","seq":0,"transition":"T","finish":2,"consumed":{}}',
        ],
        'run of net "M"': ['{"event":"begin","net":"M","seed":0,"policy":"order"}'],
        "no 'begin' header": ['{"time":0,"event":"stop","reason":"quiescent","firings":0}'],
    }
    for message, lines in cases.items():
        with pytest.raises(PnlError) as info:
            load_timeline(net, _trace(tmp_path, lines))
        assert message in info.value.render()
        assert ":" in info.value.render().split(" error: ")[0]


def test_every_step_from_snapshots(tmp_path: Path) -> None:
    net = pnl.loads(NET, "m.pnl")
    recs = [json.loads(BEGIN)] + [
        {"time": 0, "event": "stop", "reason": "quiescent", "firings": 0}
    ] * 5
    tl = timeline(net, recs, every=2)
    assert [tl.marking(k) for k in range(6)] == [(1, 0)] * 6
    with pytest.raises(IndexError):
        tl.marking(7)


# ------------------------------------------------------------------ in the browser


def _chromium() -> str | None:
    for name in ("chromium", "chromium-browser"):
        exe = shutil.which(name)
        if exe:
            return exe
    return None


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    sync_api = pytest.importorskip("playwright.sync_api")
    exe = _chromium()
    if exe is None:
        pytest.skip("Debian's chromium is not installed (.ci/setup installs it)")
    with sync_api.sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=exe, args=["--no-sandbox"])
        yield b
        b.close()


class Page:
    """A page opened from ``file://``, every request and console message recorded."""

    def __init__(self, browser: Any, html: Path, fragment: str = "", ready: bool = True) -> None:
        self.page = browser.new_page(viewport={"width": 1100, "height": 800})
        self.console: list[str] = []
        self.requests: list[str] = []
        self.page.on("console", lambda m: self.console.append(f"{m.type}: {m.text}"))
        self.page.on("pageerror", lambda e: self.console.append(f"pageerror: {e}"))
        self.page.route("**/*", self._route)
        self.url = html.resolve().as_uri()
        self.page.goto(self.url + fragment)
        if ready:
            self.page.wait_for_selector("html[data-ready=true]")

    def _route(self, route: Any) -> None:
        self.requests.append(route.request.url)
        if route.request.url.split("#")[0] == self.url:
            route.continue_()
        else:
            route.abort()

    def wait_for(self, expression: str, timeout: float = 5.0) -> None:
        """Poll ``expression`` until true (the page's CSP forbids wait_for_function's eval)."""
        end = time.monotonic() + timeout
        while not self.page.evaluate(expression):
            assert time.monotonic() < end, f"timed out waiting for {expression}"
            self.page.wait_for_timeout(20)

    def tokens(self) -> dict[str, int]:
        pairs = self.page.evaluate(
            "Array.from(document.querySelectorAll('[data-place]'))"
            ".map(e => [e.dataset.place, +e.dataset.tokens])"
        )
        return dict(pairs)

    def enabled(self) -> set[str]:
        names = self.page.evaluate(
            "Array.from(document.querySelectorAll('[data-transition][data-enabled=true]'))"
            ".map(e => e.dataset.transition)"
        )
        return set(names)

    def close(self) -> None:
        assert self.console == [], self.console
        assert self.requests == [self.url], self.requests
        self.page.close()


def _not_blank(png: bytes) -> None:
    import io

    import matplotlib.image

    img = matplotlib.image.imread(io.BytesIO(png), format="png")
    dark = (img[:, :, :3].mean(axis=2) < 0.5).mean()
    assert 0.005 < dark < 0.5, dark  # lines and text, on a light background
    assert len({tuple(px) for px in img[::7, ::7, :3].reshape(-1, 3).tolist()}) > 8


# goto(k) for each k, then read back the step and the SVG's attributes
SAMPLE = """ks => ks.map(k => [k, window.pnl.goto(k) === k ? window.pnl.step : -1,
    Array.from(document.querySelectorAll('[data-place]'))
        .map(e => [e.dataset.place, +e.dataset.tokens]),
    Array.from(document.querySelectorAll('[data-transition][data-enabled=true]'))
        .map(e => e.dataset.transition)])"""


@pytest.mark.parametrize("name", ["pcb", "philosophers"])
def test_page_shows_the_interpreters_markings(
    browser: Any, runs: dict[str, dict[str, Any]], name: str
) -> None:
    run = runs[name]
    net, states = run["net"], run["states"]
    folded = fold_trace(net, run["trace"])
    page = Page(browser, run["html"])
    steps = page.page.evaluate("window.pnl.steps")
    assert steps == len(states) and page.page.evaluate("window.pnl.step") == 0
    rng = random.Random(7)
    ks = [0, 1, steps, steps - 1, *rng.sample(range(steps + 1), 25), 5, 4, 3]
    names = net.place_names
    seen = page.page.evaluate(SAMPLE, ks)
    for k, (step, got, tokens, enabled) in zip(ks, seen, strict=True):
        assert got == step == k
        shown = dict(tokens)
        assert shown == dict(zip(names, folded[k], strict=True)), k
        state = states[k - 1] if k else None
        if state is not None:  # the interpreter's own marking at that event
            assert shown == dict(zip(names, state[0], strict=True)), k
            assert set(enabled) == set(state[1]), k
    _not_blank(page.page.screenshot())
    page.close()


def test_fragment_keys_and_slider(browser: Any, runs: dict[str, dict[str, Any]]) -> None:
    run = runs["pcb"]
    folded = fold_trace(run["net"], run["trace"])
    page = Page(browser, run["html"], "#step=17")
    p = page.page
    assert p.evaluate("window.pnl.step") == 17
    assert page.tokens() == dict(zip(run["net"].place_names, folded[17], strict=True))
    p.keyboard.press("ArrowRight")
    p.keyboard.press("ArrowRight")
    p.keyboard.press("ArrowLeft")
    assert p.evaluate("window.pnl.step") == 18
    p.keyboard.press("End")
    assert p.evaluate("window.pnl.step") == p.evaluate("window.pnl.steps")
    p.keyboard.press("Home")
    p.fill("#slider", "40")
    assert p.evaluate("window.pnl.step") == 40
    assert "step 40 / " in p.inner_text("#status")
    page.wait_for("location.hash === '#step=40'")
    p.evaluate("location.hash = '#step=9'")
    page.wait_for("window.pnl.step === 9")
    p.keyboard.press(" ")
    page.wait_for("window.pnl.step > 9")
    p.keyboard.press(" ")
    assert p.evaluate("window.pnl.playing") is False
    p.click("#play")  # the button keeps no focus that a space would click again
    assert p.evaluate("window.pnl.playing") is True
    p.keyboard.press(" ")
    p.wait_for_timeout(50)
    assert p.evaluate("window.pnl.playing") is False
    page.close()


def test_subnets_fold(browser: Any, runs: dict[str, dict[str, Any]]) -> None:
    run = runs["philosophers"]
    page = Page(browser, run["html"])
    p = page.page
    p.evaluate("window.pnl.goto(30)")
    p.click("g.cluster[data-cluster='ph2'] text")
    assert p.is_hidden("[data-place='ph2.eating']")
    assert p.is_visible("[data-place='fork2']")
    summary = p.text_content("g.foldbox[data-folded='ph2'] .summary") or ""
    tokens = sum(v for k, v in page.tokens().items() if k.startswith("ph2."))
    assert summary.startswith(f"{tokens} tokens")
    p.click("g.foldbox[data-folded='ph2']")
    assert p.is_visible("[data-place='ph2.eating']")
    page.close()


# ------------------------------------------------------------------ witnesses


def test_witness_records_play_the_abstraction() -> None:
    from pnl.compiler.analysis.verify import replay
    from pnl.compiler.pages.trace_states import witness_records

    net = pnl.load(ROOT / "models/philosophers.pnl")
    steps = ["ph0.TAKE_LEFT", "ph0.TAKE_RIGHT:start", "ph2.TAKE_LEFT", "ph0.TAKE_RIGHT:finish"]
    tl = timeline(net, witness_records(net, steps))
    seen = replay(net, steps)
    assert [tl.marking(k) for k in range(len(steps) + 1)] == [tuple(m) for m in seen]
    assert [net.transitions[t].name for _, t, _ in tl.in_flight(3)] == ["ph0.TAKE_RIGHT"]
    with pytest.raises(ValueError, match="not a step"):
        witness_records(net, ["ph0.TAKE_RIGHT:finish"])


def test_verify_witness_html(
    browser: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from pnl.compiler.analysis.verify import Options, replay, verify

    model = str(ROOT / "models/philosophers.pnl")
    out = tmp_path / "w.html"
    assert main(["verify", "--untimed", model, "--witness-html", str(out)]) == 1
    assert "witness of deadlock_free" in capsys.readouterr().err
    net = pnl.load(model)
    witness = verify(net, Options(untimed=True)).deadlock_free.witness
    assert witness
    last = dict(zip(net.place_names, replay(net, witness, untimed=True)[-1], strict=True))
    page = Page(browser, out, f"#step={len(witness)}")
    p = page.page
    assert p.evaluate("[window.pnl.step, window.pnl.steps]") == [len(witness)] * 2
    assert page.tokens() == last
    assert page.enabled() == set()  # a deadlock
    red = p.evaluate("Array.from(document.querySelectorAll('.final')).map(e => e.dataset.place)")
    assert set(red) == {name for name, n in last.items() if n > 0}
    p.evaluate("window.pnl.goto(0)")
    assert p.evaluate("document.querySelectorAll('.final').length") == 0
    page.close()


def test_robot_net_trace_page(
    browser: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``pnlc robot --net-trace``: Robot 3's net, ten components, animated."""
    lines = (ROOT / "models/dual_arm/components_100.csv").read_text().splitlines()
    comps = tmp_path / "c.csv"
    comps.write_text("\n".join(lines[:11]) + "\n")  # the header and ten components
    model = str(ROOT / "models/dual_arm/robot3.pnl")
    trace, html = tmp_path / "net.jsonl", tmp_path / "r3.html"
    args = ["robot", model, "--components", str(comps), "--sd", "2", "--net-trace", str(trace)]
    assert main(args) == 0
    assert main(["animate", str(trace), "--model", model, "-o", str(html)]) == 0
    capsys.readouterr()
    net = pnl.load(model)
    folded = fold_trace(net, trace)
    page = Page(browser, html)
    steps = page.page.evaluate("window.pnl.steps")
    assert steps == len(folded) - 1 > 1000
    ks = random.Random(3).sample(range(steps + 1), 12)
    for k, (_, got, tokens, _) in zip(ks, page.page.evaluate(SAMPLE, ks), strict=True):
        assert got == k and dict(tokens) == dict(zip(net.place_names, folded[k], strict=True))
    page.close()


# ------------------------------------------------------------------ notebooks


def test_net_repr_svg() -> None:
    svg = pnl.load(ROOT / "models/philosophers.pnl")._repr_svg_()
    assert svg is not None and "<svg" in svg and "TAKE_LEFT" in svg


def test_timeline_repr_html_in_the_browser(
    browser: Any, runs: dict[str, dict[str, Any]], tmp_path: Path
) -> None:
    run = runs["philosophers"]
    tl = load_timeline(run["net"], run["trace"])
    cell = tmp_path / "cell.html"
    cell.write_text(f"<!DOCTYPE html><html><body>{tl._repr_html_()}</body></html>")
    page = Page(browser, cell, ready=False)
    frame = page.page.frames[1]
    frame.wait_for_selector("html[data-ready=true]")
    assert frame.evaluate("window.pnl.steps") == tl.steps
    assert frame.evaluate("window.pnl.goto(12)") == 12
    shown = dict(frame.evaluate(SAMPLE, [12])[0][2])
    assert shown == dict(zip(run["net"].place_names, tl.marking(12), strict=True))
    page.close()


# ------------------------------------------------------------------ robot runs

ROBOT = """ks => ks.map(k => { window.pnl.goto(k);
    const arm = a => document.querySelector(`[data-arm="${a}"]`);
    const box = a => { const b = arm(a).querySelector('rect.body').getBBox();
                       return [b.x, b.y, b.x + b.width, b.y + b.height]; };
    return [window.pnl.step, +arm(1).dataset.x, +arm(1).dataset.y, +arm(2).dataset.x,
            +arm(2).dataset.y, document.querySelectorAll('.ws-comp.s5').length,
            document.querySelectorAll('.collision').length, box(1), box(2)]; })"""


def test_robot_html(browser: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``pnlc robot --html``: the arms where the position trace has them at the step's
    time, the components placed by the net's place_component actions so far."""
    lines = (ROOT / "models/dual_arm/components_100.csv").read_text().splitlines()
    comps = tmp_path / "c.csv"
    comps.write_text("\n".join(lines[:11]) + "\n")
    model = str(ROOT / "models/dual_arm/robot3.pnl")
    html, pos, net_trace = tmp_path / "r.html", tmp_path / "pos.jsonl", tmp_path / "net.jsonl"
    args = ["robot", model, "--components", str(comps), "--sd", "2", "--html", str(html)]
    assert main([*args, "--trace", str(pos), "--net-trace", str(net_trace)]) == 0
    capsys.readouterr()
    net = pnl.load(model)
    events = [json.loads(line) for line in net_trace.read_text().splitlines()[1:]]
    places = {t.name for t in net.transitions if t.action and t.action.name == "place_component"}
    records = [json.loads(line) for line in pos.read_text().splitlines()]
    page = Page(browser, html)
    steps = page.page.evaluate("window.pnl.steps")
    assert steps == len(events)
    ks = [0, steps, *random.Random(5).sample(range(steps + 1), 20)]
    for k, (step, x1, y1, x2, y2, placed, hits, b1, b2) in zip(
        ks, page.page.evaluate(ROBOT, ks), strict=True
    ):
        now = events[k - 1]["time"] if k else 0
        rec = [r for r in records if r["time"] <= now][-1]
        assert step == k and [x1, y1] == rec["arm1"] and [x2, y2] == rec["arm2"], k
        apart = b1[2] <= b2[0] or b2[2] <= b1[0] or b1[3] <= b2[1] or b2[3] <= b1[1]
        assert apart and hits == 0, k  # the bodies drawn apart, no collision flagged
        started = [e for e in events[:k] if e["event"] in ("start", "fire")]
        assert placed == sum(1 for e in started if e["transition"] in places), k
    page.page.evaluate(f"window.pnl.goto({steps})")
    assert "placed 10 of 10" in page.page.inner_text("#robotinfo")
    _not_blank(page.page.screenshot())
    page.close()


def test_workspace_flags_collisions_and_checks_placements() -> None:
    from pnl.runtime.robot.components import read_csv
    from pnl.runtime.robot.view import workspace

    net = pnl.load(ROOT / "models/dual_arm/robot3.pnl")
    comps = read_csv(ROOT / "models/dual_arm/components_100.csv")[:3]
    header = [{"event": "begin", "net": net.name, "seed": 0, "policy": "order"}]
    pos = [
        {"time": 0, "arm1": [0, 140], "arm2": [500, 140], "placed": 0},
        {"time": 1, "arm1": [300, 140], "arm2": [200, 100], "placed": 0},  # overlap
        {"time": 2, "arm1": [300, 140], "arm2": [200, 80], "placed": 0},  # DY = 0: apart
    ]
    data = workspace(net, comps, header, pos, 2, 64)
    assert data["collide"] == [0, 1, 0] and data["sd"] == 20
    with pytest.raises(ValueError, match="does not follow this robot"):
        workspace(net, comps, header, [{**pos[0], "placed": 1}], 2, 64)


EXPERIMENT = """name = "tiny"
title = "Tiny sweep"
host = "dual-arm-robot"
seeds = [1, 2]
[components]
counts = [8]
[[robots]]
name = "one-arm"
model = "{root}/models/dual_arm/robot1.pnl"
[[robots]]
name = "ca"
model = "{root}/models/dual_arm/robot3.pnl"
safety_distance = [0, 2]
[measure]
baselines = ["one-arm"]
[html]
robots = ["ca SD 2"]
seeds = [2]
"""


def test_experiment_html(browser: Any, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """``pnlc experiment --html``: a page for the run the [html] table selects, which is
    the run the sweep measured: its net events and arm positions are those of the same run
    made directly (same list, same seed)."""
    from pnl.runtime import MemoryTrace
    from pnl.runtime.robot.facade import load_experiment
    from pnl.runtime.robot.run import run_robot
    from pnl.runtime.robot.sweep import plan

    toml = tmp_path / "tiny.toml"
    toml.write_text(EXPERIMENT.format(root=ROOT))
    out = tmp_path / "out"
    assert main(["experiment", str(toml), "--out", str(out), "--html", "--no-progress"]) == 0
    assert "wrote 1 pages" in capsys.readouterr().out
    pages = sorted(p.name for p in (out / "html").iterdir())
    assert pages == ["ca-sd2-n8-seed2.html", "index.html"]
    index = (out / "html" / "index.html").read_text()
    assert 'href="ca-sd2-n8-seed2.html"' in index and "ca SD 2, 8 components, seed 2" in index
    exp = load_experiment(toml, pnl.load)
    (run,) = [
        r
        for r in plan(exp, (1, 2))[0]
        if r.robot == "ca" and r.seed == 2 and r.safety_distance == 2
    ]
    memory, pos = MemoryTrace(), tmp_path / "pos.jsonl"
    run_robot(run.net, run.files, 2, trace=pos, net_trace=memory)
    events = memory.records[1:]
    records = [json.loads(line) for line in pos.read_text().splitlines()]
    page = Page(browser, out / "html" / "ca-sd2-n8-seed2.html")
    steps = page.page.evaluate("window.pnl.steps")
    assert steps == len(events)
    ks = [0, steps, *random.Random(9).sample(range(steps + 1), 10)]
    for k, (step, x1, y1, x2, y2, *_rest) in zip(ks, page.page.evaluate(ROBOT, ks), strict=True):
        now = events[k - 1]["time"] if k else 0
        rec = [r for r in records if r["time"] <= now][-1]
        assert step == k and [x1, y1] == rec["arm1"] and [x2, y2] == rec["arm2"], k
    page.page.evaluate(f"window.pnl.goto({steps})")
    assert "placed 8 of 8" in page.page.inner_text("#robotinfo")
    assert not page.console and all(u.startswith("file://") for u in page.requests)
    page.close()


def test_experiment_html_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """A bad [html] table is an error of the experiment file (exit 2), with what is known."""
    toml = tmp_path / "bad.toml"
    toml.write_text(EXPERIMENT.format(root=ROOT).replace('"ca SD 2"', '"ca SD 9"'))
    assert main(["experiment", str(toml), "--out", str(tmp_path / "o"), "--html"]) == 2
    err = capsys.readouterr().err
    assert "[html]: 'ca SD 9' is not a robot or configuration" in err and "ca SD 2" in err
    toml.write_text(EXPERIMENT.format(root=ROOT).replace("seeds = [2]", "runs = 3"))
    assert main(["experiment", str(toml), "--out", str(tmp_path / "o"), "--html"]) == 2
    assert "unknown key 'runs'" in capsys.readouterr().err


def test_experiment_html_refuses_a_stored_run_it_cannot_redraw(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A page shows the run measured: a stored run whose steps the redrawn run does not
    reproduce (here: edited by hand) is an error, not a page of another run."""
    toml = tmp_path / "tiny.toml"
    toml.write_text(EXPERIMENT.format(root=ROOT))
    out = tmp_path / "out"
    assert main(["experiment", str(toml), "--out", str(out), "--no-progress"]) == 0
    for f in (out / "runs").glob("*.json"):
        doc = json.loads(f.read_text())
        doc["measures"]["steps"] += 1
        f.write_text(json.dumps(doc))
    capsys.readouterr()
    assert main(["experiment", str(toml), "--out", str(out), "--html", "--no-progress"]) == 2
    assert "the stored runs come from other inputs" in capsys.readouterr().err


# ------------------------------------------------------------------ Firefox


@pytest.fixture(scope="module")
def firefox() -> Iterator[Any]:
    """Debian's firefox-esr over WebDriver BiDi (no driver binary; ``.ci/setup`` installs
    it and the ``websockets`` client)."""
    pytest.importorskip("websockets")
    from firefox_bidi import Firefox
    from firefox_bidi import firefox as find

    exe = find()
    if exe is None:
        pytest.skip("Firefox is not installed (.ci/setup installs firefox-esr)")
    fx = Firefox(exe)
    yield fx
    fx.close()


@pytest.mark.slow
@pytest.mark.parametrize("name", ["pcb", "philosophers"])
def test_page_in_firefox(firefox: Any, runs: dict[str, dict[str, Any]], name: str) -> None:
    """The same page in Firefox: after goto(k) every place shows the interpreter's
    marking, no console message, no request but the page itself, a drawn screenshot."""
    run = runs[name]
    net, states = run["net"], run["states"]
    url = firefox.open(run["html"])
    end = time.monotonic() + 10
    while not firefox.evaluate("document.documentElement.dataset.ready === 'true'"):
        assert time.monotonic() < end, "the page did not get ready"
        time.sleep(0.05)
    steps = firefox.evaluate("window.pnl.steps")
    assert steps == len(states) and firefox.evaluate("window.pnl.step") == 0
    ks = [0, steps, *random.Random(11).sample(range(steps + 1), 15), 2, 1]
    seen = firefox.evaluate(f"({SAMPLE})({json.dumps(ks)})")
    folded = fold_trace(net, run["trace"])
    for k, (step, got, tokens, enabled) in zip(ks, seen, strict=True):
        assert got == step == k
        assert dict(tokens) == dict(zip(net.place_names, folded[k], strict=True)), k
        if k:
            state = states[k - 1]
            if state is not None:
                assert set(enabled) == set(state[1]), k
    _not_blank(firefox.screenshot())
    assert firefox.console() == []  # no message while it played
    # Firefox's BiDi reports no network events for file:// pages: that no request leaves
    # the page is checked in Chromium (every request intercepted) and is what its policy
    # says in every browser, Firefox included (a fetch is refused, and reported)
    csp = "document.querySelector('meta[http-equiv=Content-Security-Policy]').content"
    assert firefox.evaluate(csp).startswith("default-src 'none';")
    refused = """new Promise(done => {
        document.addEventListener('securitypolicyviolation',
                                  e => done(e.effectiveDirective), {once: true});
        fetch('http://127.0.0.1:9/x').catch(() => 0); })"""
    assert firefox.evaluate(refused) == "connect-src"  # the policy, not the network, refused
    assert [m for m in firefox.console() if "Content-Security-Policy" in m]  # and said so
    assert url.startswith("file://")
