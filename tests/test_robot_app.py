"""The robot application's seams: what its callers hand in (the front end to
``facade.load_experiment``, the page maker to ``pages.write_pages``) and the recorded run
(``run.run_recorded``) that ``pnlc robot`` and the pages share."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

import pnl
from pnl.ir import Net
from pnl.runtime.robot.components import read_csv
from pnl.runtime.robot.facade import ExperimentError, load_experiment, run_experiment
from pnl.runtime.robot.pages import PageError, write_pages
from pnl.runtime.robot.run import has_collision_manager, run_recorded, run_robot
from pnl.runtime.robot.sweep import Run, RunStore

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models" / "dual_arm"

TINY = """
name = "tiny"
title = "tiny"
host = "dual-arm-robot"
seed = 1
[components]
counts = [6]
[[robots]]
name = "one-arm"
model = "{models}/robot1.pnl"
[[robots]]
name = "ca"
model = "{models}/robot3.pnl"
safety_distance = [2]
[measure]
baselines = ["one-arm"]
[html]
robots = ["ca SD 2"]
"""


def _tiny(tmp_path: Path) -> Path:
    f = tmp_path / "tiny.toml"
    f.write_text(TINY.replace("{models}", str(MODELS)))
    return f


def test_the_caller_hands_in_the_front_end(tmp_path: Path) -> None:
    seen: list[str] = []

    def load(path: str) -> Net:
        seen.append(Path(path).name)
        return pnl.load(path)

    exp = load_experiment(_tiny(tmp_path), load)
    assert seen == ["robot1.pnl", "robot3.pnl"]
    assert [r.net.name for r in exp.robots if r.net is not None] == ["Robot1", "Robot3"]
    broken = tmp_path / "broken.pnl"
    broken.write_text("net broken {")
    bad = tmp_path / "bad.toml"
    bad.write_text(_tiny(tmp_path).read_text().replace(f"{MODELS}/robot3.pnl", str(broken)))
    with pytest.raises(ExperimentError, match=r"broken\.pnl:1:\d+: error: syntax error"):
        load_experiment(bad, pnl.load)


def test_pages_are_drawn_by_the_callers_maker_and_checked(tmp_path: Path) -> None:
    out = tmp_path / "out"
    result = run_experiment(load_experiment(_tiny(tmp_path), pnl.load), out_dir=out)
    assert result.succeeded and len(RunStore(out)) == 2 and len(RunStore(None)) == 0
    drawn: list[str] = []

    def make(run: Run, title: str) -> tuple[str, dict[str, Any]]:
        res = run_robot(run.net, run.files, run.safety_distance, run.pcbs)
        drawn.append(title)
        measures = {"steps": res.steps, "completed": res.completed}
        return f"<p>{title}</p>", measures | {"collisions": res.collisions, "placed": res.placed}

    written = write_pages(result, out, make)
    assert [p.name for p in written] == ["ca-sd2-n6-seed1.html", "index.html"]
    assert drawn == ["tiny: ca SD 2, 6 components, seed 1"]
    assert written[0].read_text() == f"<p>{drawn[0]}</p>"
    assert 'href="ca-sd2-n6-seed1.html"' in written[1].read_text()

    def other(run: Run, title: str) -> tuple[str, dict[str, Any]]:
        page, measures = make(run, title)
        return page, measures | {"steps": measures["steps"] + 1}

    with pytest.raises(PageError, match="the run drawn took"):
        write_pages(result, out, other)

    def failing(run: Run, title: str) -> tuple[str, dict[str, Any]]:
        raise ValueError("no page")

    with pytest.raises(PageError, match="ca SD 2, 6 components, seed 1: no page"):
        write_pages(result, out, failing)


def test_a_recorded_run_is_the_run(tmp_path: Path) -> None:
    net = pnl.load(str(MODELS / "robot3.pnl"))
    assert has_collision_manager(net)
    assert not has_collision_manager(pnl.load(str(MODELS / "robot1.pnl")))
    comps = read_csv(MODELS / "components_100.csv")[:6]
    plain = run_robot(net, comps, 2, trace=tmp_path / "plain.jsonl")
    trace, net_trace = tmp_path / "pos.jsonl", tmp_path / "net.jsonl"
    rec = run_recorded(net, comps, 2, trace=str(trace), net_trace=str(net_trace), record=True)
    assert rec.result.measures() == plain.measures() and rec.result.succeeded
    assert rec.positions == trace.read_text() == (tmp_path / "plain.jsonl").read_text()
    assert rec.records is not None and rec.records[0] == json.loads(
        net_trace.read_text().splitlines()[0]
    )
    assert len(rec.records) == len(net_trace.read_text().splitlines())
    bare = run_recorded(net, comps, 2)
    assert bare.records is None and bare.positions is None
    assert bare.result.measures() == plain.measures()
    with pytest.raises(OSError):
        run_recorded(net, comps, 2, net_trace=str(trace / "x.jsonl"))
