"""Whole runs of the robot nets with the virtual robot: every run completes without
collision (the real Fig. 8 sweep plus more seeds), the traps of the naive procedure,
the in-turns exclusion, the position trace and ``pnlc robot``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import pnl
from pnl.cli import main
from pnl.ir import Net
from pnl.runtime.robot.components import generate, list_seed, read_csv
from pnl.runtime.robot.facade import load_experiment, run_experiment
from pnl.runtime.robot.geometry import GEOMETRY as G
from pnl.runtime.robot.run import run_robot
from pnl.runtime.robot.strategy import leg, prepare

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models" / "dual_arm"
SDS = range(8)


def _net(name: str) -> Net:
    return pnl.load(str(MODELS / name))


@pytest.fixture(scope="module")
def nets() -> dict[str, Net]:
    return {n: _net(f"{n}.pnl") for n in ("robot1", "robot2", "robot3", "robot4")}


@pytest.mark.slow
def test_fig8_sweep_completes_without_collision() -> None:
    """The real sweep of fig8.toml (stored lists of 100, 200, 300; SD 0..7)."""
    result = run_experiment(load_experiment(MODELS / "fig8.toml", pnl.load))
    assert len(result.rows) == 3 * 10
    for row in result.rows:
        assert row["completed"], row
        assert row["collisions"] == 0 and row["out_of_range"] == 0, row
        assert row["placed"] == row["components"]
        # nor between time steps, at every SD (docs/robot.md, section 8)
        assert row["swept_collisions"] == 0, row
    one = [r for r in result.rows if r["robot"] == "one-arm"]
    assert all(r["performance"] == 1.0 for r in one)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [2, 3, 4, 5, 6])
def test_more_seeds_complete_without_collision(nets: dict[str, Net], seed: int) -> None:
    """Lists of 100 from other seeds: every robot, every SD, and Robot 4 too."""
    comps = generate(100, list_seed(seed, 100))
    runs = [run_robot(nets["robot1"], comps), run_robot(nets["robot2"], comps)]
    for sd in SDS:
        runs.append(run_robot(nets["robot3"], comps, sd=sd))
        runs.append(run_robot(nets["robot4"], prepare(comps, "nearest", "split"), sd=sd))
    for r in runs:
        assert r.completed and r.collisions == 0 and r.out_of_range == 0 and r.swept == 0, r


def test_several_pcbs(nets: dict[str, Net]) -> None:
    comps = generate(30, 11)
    one = run_robot(nets["robot3"], comps, sd=2)
    three = run_robot(nets["robot3"], comps, sd=2, pcbs=3)
    assert three.completed and three.placed == 90 and three.extra["pcbs_ejected"] == 3
    assert three.extra["pcbs_fed"] == 2 and three.steps > 2 * one.steps


def test_one_arm_steps_are_the_sum_of_its_legs(nets: dict[str, Net]) -> None:
    """Robot 1 is never disturbed: its steps are the legs plus 1 per pick and place."""
    comps = read_csv(MODELS / "components_100.csv")
    here, expected = G.start(1), 0
    for c in comps:
        expected += leg(here, c.pick()) + 1 + leg(c.pick(), c.place()) + 1
        here = c.place()
    assert run_robot(nets["robot1"], comps).steps == expected


def test_empty_list(nets: dict[str, Net]) -> None:
    for name, sd in (("robot1", None), ("robot2", None), ("robot3", 3)):
        r = run_robot(nets[name], [], sd=sd)
        assert r.completed and r.placed == 0


def test_naive_x_margin_gets_stuck(nets: dict[str, Net]) -> None:
    """Trap 1: with SD_x = SD > home gap an arm parked at home cannot step further
    homeward, and the other arm's target near that home is never reached."""
    comps = read_csv(MODELS / "components_100.csv")
    naive = run_robot(nets["robot3"], comps, sd=7, cap_x_margin=False, limit=20_000)
    assert not naive.completed and naive.reason == "until" and naive.placed < 100
    fixed = run_robot(nets["robot3"], comps, sd=7)
    assert fixed.completed


def test_idle_arm_without_parking_gets_stuck() -> None:
    """Trap 2: an idle arm left where it placed its last component blocks the other
    arm's last target forever; HOMING / PARKING in arm.pnl is the fix."""
    naive = _net("naive/robot3_no_parking.pnl")
    comps = read_csv(MODELS / "components_200.csv")
    r = run_robot(naive, comps, sd=1, limit=20_000)
    assert not r.completed and r.reason == "until" and r.placed < 200
    assert run_robot(_net("robot3.pnl"), comps, sd=1).completed


def test_in_turns_arms_never_share_the_space(nets: dict[str, Net], tmp_path: Path) -> None:
    comps = read_csv(MODELS / "components_100.csv")
    trace = tmp_path / "t.jsonl"
    r = run_robot(nets["robot2"], comps, trace=trace)
    assert r.completed
    both_inside = 0
    lines = trace.read_text().splitlines()
    for line in lines:
        rec = json.loads(line)
        if rec["arm1"][0] > G.shared_left * 10 and rec["arm2"][0] < G.shared_right * 10:
            both_inside += 1
    assert len(lines) > 1000 and both_inside == 0


def test_trace_has_both_arms_at_every_time_step(nets: dict[str, Net], tmp_path: Path) -> None:
    comps = generate(10, 4)
    trace = tmp_path / "t.jsonl"
    r = run_robot(nets["robot3"], comps, sd=1, trace=trace)
    recs = [json.loads(line) for line in trace.read_text().splitlines()]
    times = [rec["time"] for rec in recs]
    assert times == list(range(len(recs)))  # one line per time step, from 0
    assert set(recs[0]) == {"time", "arm1", "arm2", "placed"}
    assert recs[-1]["placed"] == 10 and r.completed
    # consecutive records differ by at most one step per axis and arm
    for a, b in zip(recs, recs[1:], strict=False):
        for arm in ("arm1", "arm2"):
            assert all(abs(p - q) <= 10 for p, q in zip(a[arm], b[arm], strict=True))
    # the checker saw every distinct state
    distinct = [
        a
        for a, b in zip(recs, [None, *recs], strict=False)
        if b is None or (a["arm1"], a["arm2"], a["placed"]) != (b["arm1"], b["arm2"], b["placed"])
    ]
    assert r.check.states == len(distinct)


def test_cli_robot(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    comps = str(MODELS / "components_100.csv")
    assert main(["robot", str(MODELS / "robot3.pnl"), "--components", comps, "--sd", "3"]) == 0
    assert "completed: 100/100 placed" in capsys.readouterr().out
    out = tmp_path / "r.jsonl"
    args = ["robot", str(MODELS / "robot1.pnl"), "--components", comps, "--json"]
    assert main([*args, "--trace", str(out)]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["completed"] and doc["collisions"] == 0 and out.stat().st_size > 0
    # the naive margin gets stuck: exit 1, honestly reported
    naive = ["robot", str(MODELS / "robot3.pnl"), "--components", comps, "--sd", "7"]
    assert main([*naive, "--naive", "--limit", "8000"]) == 1
    assert "NOT completed" in capsys.readouterr().out
    # bad input: exit 2, a message, no traceback
    assert main(["robot", str(MODELS / "robot3.pnl"), "--components", comps]) == 2
    assert "--sd" in capsys.readouterr().err
    assert main(["robot", str(MODELS / "robot1.pnl"), "--components", comps, "--sd", "1"]) == 2
    bad = tmp_path / "bad.csv"
    bad.write_text("feeder,x,y\n40,100,100\n")
    assert main(["robot", str(MODELS / "robot1.pnl"), "--components", str(bad)]) == 2
    assert "bad.csv:2: feeder 40" in capsys.readouterr().err
    assert main(["robot", str(tmp_path / "none.pnl"), "--components", comps]) == 2


def test_in_turns_with_zones_variant(tmp_path: Path) -> None:
    """Zhou and Leu's reading: separate permissions for the feeder and the PCB zone."""
    net = _net("robot2_zones.pnl")
    comps = read_csv(MODELS / "components_100.csv")
    trace = tmp_path / "z.jsonl"
    r = run_robot(net, comps, trace=trace)
    assert r.completed and r.collisions == 0 and r.out_of_range == 0
    one = run_robot(_net("robot1.pnl"), comps)
    single = run_robot(_net("robot2.pnl"), comps)
    assert single.steps > r.steps > one.steps  # better than one permission, worse than one arm

    def zones(x: int, y: int, arm: int) -> set[str]:
        inside = x > G.shared_left * 10 if arm == 1 else x < G.shared_right * 10
        if not inside:
            return set()
        return ({"feeder"} if y < 80 else set()) | ({"pcb"} if y > 20 else set())

    shared_zone = 0
    for line in trace.read_text().splitlines():
        rec = json.loads(line)
        if zones(*rec["arm1"], 1) & zones(*rec["arm2"], 2):
            shared_zone += 1
    assert shared_zone == 0
    for seed in (2, 3):
        again = run_robot(net, generate(100, list_seed(seed, 100)))
        assert again.completed and again.collisions == 0
