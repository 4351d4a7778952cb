"""Declared experiments: the TOML file, the sweep, JSON + chart, ``pnlc experiment``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pnl.cli import main
from pnl.experiment import ExperimentError, load_experiment, run_experiment, write_outputs

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models" / "dual_arm"

SMALL = """
name = "small"
title = "small sweep"
host = "dual-arm-robot"
seed = 1

[components]
counts = [12, 20]

[[robots]]
name = "one-arm"
model = "{models}/robot1.pnl"

[[robots]]
name = "in-turns"
model = "{models}/robot2.pnl"

[[robots]]
name = "collision-avoidance"
model = "{models}/robot3.pnl"
safety_distance = [0, 5]

[measure]
baselines = ["one-arm"]
"""


def _write(tmp_path: Path, text: str) -> Path:
    f = tmp_path / "exp.toml"
    f.write_text(text.replace("{models}", str(MODELS)))
    return f


def test_fig8_file_declares_the_papers_sweep() -> None:
    exp = load_experiment(MODELS / "fig8.toml")
    assert exp.name == "fig8" and exp.counts == (100, 200, 300)
    assert [r.name for r in exp.robots] == ["one-arm", "in-turns", "collision-avoidance"]
    assert exp.robots[2].safety_distances == tuple(range(8))
    assert exp.robots[0].safety_distances == (None,) and exp.baselines == ("one-arm",)


def test_small_sweep_rows_json_and_chart(tmp_path: Path) -> None:
    exp = load_experiment(_write(tmp_path, SMALL))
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
    assert [p.name for p in written] == ["small.json", "small.png", "small.svg"]
    doc = json.loads((tmp_path / "out" / "small.json").read_text())
    assert doc["seed"] == 3 and doc["rows"] == result.rows
    assert (tmp_path / "out" / "small.png").read_bytes()[:4] == b"\x89PNG"
    # --seed generated the lists and kept them next to the results
    assert (tmp_path / "out" / "components_12_seed3.csv").is_file()


def test_seed_changes_the_lists_and_is_deterministic(tmp_path: Path) -> None:
    exp = load_experiment(_write(tmp_path, SMALL))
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
]


@pytest.mark.parametrize(("text", "message"), BAD)
def test_bad_experiment_files(tmp_path: Path, text: str, message: str) -> None:
    with pytest.raises(ExperimentError, match=message):
        load_experiment(_write(tmp_path, text))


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
    (tmp_path / "file").write_text("")
    assert main(["experiment", str(f), "--out", str(tmp_path / "file")]) == 2
