"""Declared experiments: the TOML file, the sweep, JSON + chart, ``pnlc experiment``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from builders import three_robots, write_experiment

import pnl
from pnl.cli import main
from pnl.runtime.robot.facade import ExperimentError, load_experiment, run_experiment, write_outputs

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models" / "dual_arm"

SMALL = """
name = "small"
title = "small sweep"
host = "dual-arm-robot"
seed = 1

[components]
counts = [12, 20]
""" + three_robots("[0, 5]")


def _write(tmp_path: Path, text: str) -> Path:
    return write_experiment(tmp_path, text)


def test_fig8_file_declares_the_papers_sweep() -> None:
    exp = load_experiment(MODELS / "fig8.toml", pnl.load)
    assert exp.name == "fig8" and exp.counts == (100, 200, 300)
    assert [r.name for r in exp.robots] == ["one-arm", "in-turns", "collision-avoidance"]
    assert exp.robots[2].safety_distances == tuple(range(8))
    assert exp.robots[0].safety_distances == (None,) and exp.baselines == ("one-arm",)


def test_small_sweep_rows_json_and_chart(tmp_path: Path) -> None:
    exp = load_experiment(_write(tmp_path, SMALL), pnl.load)
    result = run_experiment(exp, seed=3, out_dir=tmp_path / "out")
    assert len(result.rows) == 2 * 4
    keys = {
        "components",
        "robot",
        "safety_distance",
        "steps",
        "performance",
        "collisions",
        "completed",
    }
    for row in result.rows:
        assert keys <= set(row) and row["completed"] and row["collisions"] == 0
        base = next(
            r
            for r in result.rows
            if r["robot"] == "one-arm" and r["components"] == row["components"]
        )
        assert row["performance"] == round(base["steps"] / row["steps"], 4)
    written = write_outputs(result, tmp_path / "out")
    names = ["small.json", "small.csv", "small_stats.csv", "small.png", "small.svg"]
    assert [p.name for p in written] == names
    doc = json.loads((tmp_path / "out" / "small.json").read_text())
    assert doc["seed"] == 3 and doc["seeds"] == [3] and doc["rows"] == result.rows
    assert len(doc["stats"]) == len(result.rows)  # one seed: one run per grid point
    assert (tmp_path / "out" / "small.png").read_bytes()[:4] == b"\x89PNG"
    # --seed generated the lists and kept them next to the results
    assert (tmp_path / "out" / "components_12_seed3.csv").is_file()


def test_seed_changes_the_lists_and_is_deterministic(tmp_path: Path) -> None:
    exp = load_experiment(_write(tmp_path, SMALL), pnl.load)
    a = run_experiment(exp, seed=3).rows
    b = run_experiment(exp, seed=3).rows
    c = run_experiment(exp, seed=4).rows
    assert a == b and [r["steps"] for r in a] != [r["steps"] for r in c]


BAD = [
    ("name = ", "invalid TOML"),
    (SMALL.replace('host = "dual-arm-robot"', 'host = "mars-rover"'), "unknown host"),
    (SMALL.replace("counts = [12, 20]", "counts = [-1]"), "counts"),
    (SMALL.replace('"one-arm"]', '"nobody"]'), "baseline 'nobody'"),
    (SMALL.replace("robot2.pnl", "robot9.pnl"), "not found"),
    (SMALL.replace("[0, 5]", '["big"]'), "safety_distance"),
    (SMALL.replace("[components]\ncounts = [12, 20]\n", ""), "missing 'components'"),
    (SMALL.replace("seed = 1", 'seeds = "3-1"'), "is empty"),
    (SMALL.replace("seed = 1", "seeds = [1, -2]"), "'seeds' must be"),
    (SMALL + "\n[grid]\npick_tme = [1, 2]\n", "unknown setting 'pick_tme'.*pick_time"),
    (SMALL + "\n[grid]\nsafety_distance = [1]\n", "declared per robot"),
    (SMALL + "\n[grid]\npick_time = [0]\n", "'pick_time' must be >= 1"),
    (SMALL + "\n[grid]\ndelay.NOTHING = [2]\n", "robot one-arm .*no transition NOTHING"),
    (SMALL + "\n[grid]\nretreat = [6]\n", "more than the home gap 4"),
    (SMALL + "\n[grid]\npcb_width = [50]\n", "wider than the shared workspace"),
    (SMALL + '\n[paper]\n"in turns" = 0.75\n', "'in turns' is not a configuration"),
]


@pytest.mark.parametrize(("text", "message"), BAD)
def test_bad_experiment_files(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(ExperimentError, match=message):
        load_experiment(_write(tmp_path, text), pnl.load)


def test_cli_experiment(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    f = _write(tmp_path, SMALL)
    out = tmp_path / "res"
    assert main(["experiment", str(f), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "collision-avoidance SD 5" in text and "0 incomplete or colliding" in text
    assert (out / "small.json").is_file() and (out / "small.svg").is_file()
    bad = _write(tmp_path, SMALL.replace("robot2.pnl", "robot9.pnl"))
    assert main(["experiment", str(bad), "--out", str(out)]) == 2
    assert "not found" in capsys.readouterr().err
    assert main(["experiment", str(tmp_path / "none.toml"), "--out", str(out)]) == 2
    assert main(["experiment", str(f), "--out", str(out), "--seed", "-1"]) == 2
    assert main(["experiment", str(f), "--out", str(out), "--seeds", "x"]) == 2
    assert main(["experiment", str(f), "--out", str(out), "--workers", "0"]) == 2
    assert (
        main(
            [
                "experiment",
                str(f),
                "--out",
                str(out),
                "--workers",
                "2",
                "--scheduler",
                "tcp://127.0.0.1:1",
            ]
        )
        == 2
    )
    (tmp_path / "file").write_text("")
    assert main(["experiment", str(f), "--out", str(tmp_path / "file")]) == 2


def test_cli_seeds_statistics_and_resume(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    f = _write(tmp_path, SMALL.replace("counts = [12, 20]", "counts = [10]"))
    out = tmp_path / "res"
    assert main(["experiment", str(f), "--out", str(out), "--seeds", "1-3"]) == 0
    text = capsys.readouterr().out
    assert "(seeds 1-3)" in text and "12 runs ran (in-process), 0 found" in text
    lines = (out / "small.csv").read_text().splitlines()
    assert lines[0].startswith("components,robot,safety_distance,seed,steps,performance")
    assert len(lines) == 1 + 4 * 3
    doc = json.loads((out / "small.json").read_text())
    stat = next(s for s in doc["stats"] if s["robot"] == "in-turns")
    perfs = [r["performance"] for r in doc["rows"] if r["robot"] == "in-turns"]
    assert stat["performance_n"] == 3 and stat["performance_mean"] == round(sum(perfs) / 3, 4)
    assert stat["performance_ci_low"] < stat["performance_mean"] < stat["performance_ci_high"]
    # the same command again: every run is found in the store
    assert main(["experiment", str(f), "--out", str(out), "--seeds", "1-3"]) == 0
    assert "0 runs ran (in-process), 12 found" in capsys.readouterr().out
    assert (out / "small.csv").read_text().splitlines() == lines
