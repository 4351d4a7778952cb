"""The dual-arm controllers in C: Robot 1, 2 and 3 generated from ``models/dual_arm/`` and
driven by the C host ``runtime/robot/robot_host.c`` give exactly the Python run's step counts
(and firing counts) for every component list, robot and safety distance of Fig. 8, and
for component lists of other seeds."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest
from test_c_harness import ROOT, build, need

import pnl
from pnl.compiler.c.cgen import generate_c
from pnl.ir import Net

DUAL = ROOT / "models" / "dual_arm"
HOST = ROOT / "runtime" / "robot" / "robot_host.c"


def _nets() -> dict[int, Net]:
    if not (DUAL / "robot3.pnl").exists():
        pytest.skip("the dual-arm models are absent")
    return {i: pnl.load(str(DUAL / f"robot{i}.pnl")) for i in (1, 2, 3)}


def _host(nets: dict[int, Net]) -> Path:
    files: dict[str, str] = {}
    for i, net in nets.items():
        files.update(generate_c(net, prefix=f"robot{i}"))
    return build(files, HOST.read_text(), flags=("-O2",))


def _c_sweep(exe: Path, csvs: list[Path], sd_max: int = 7) -> list[dict[str, object]]:
    res = subprocess.run(
        [str(exe), "sweep", str(sd_max), *map(str, csvs)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert res.returncode in (0, 1), res.stderr
    return [json.loads(line) for line in res.stdout.splitlines()]


def _py_sweep(nets: dict[int, Net], csvs: list[Path], sd_max: int = 7) -> list[tuple]:  # type: ignore[type-arg]
    from pnl.runtime.robot.components import read_csv
    from pnl.runtime.robot.run import run_robot

    out = []
    for path in csvs:
        comps = read_csv(path)
        for robot, sds in ((1, [None]), (2, [None]), (3, list(range(sd_max + 1)))):
            for sd in sds:
                r = run_robot(nets[robot], comps, sd)
                out.append(
                    (
                        robot,
                        len(comps),
                        -1 if sd is None else sd,
                        r.steps,
                        r.completed,
                        r.collisions,
                        r.firings,
                    )
                )
    return out


def _key(d: dict[str, object]) -> tuple:  # type: ignore[type-arg]
    return (
        d["robot"],
        d["components"],
        d["sd"],
        d["steps"],
        d["completed"],
        d["collisions"],
        d["firings"],
    )


@pytest.mark.slow
def test_fig8_step_counts_equal_python() -> None:
    need("gcc")
    nets = _nets()
    csvs = [DUAL / f"components_{n}.csv" for n in (100, 200, 300)]
    c = [_key(d) for d in _c_sweep(_host(nets), csvs)]
    assert len(c) == 3 * 10
    assert all(row[4] for row in c), "every run completes"
    assert c == _py_sweep(nets, csvs)


def test_other_seeds_equal_python(tmp_path: Path) -> None:
    need("gcc")
    from pnl.runtime.robot.components import generate, list_seed, write_csv

    nets = _nets()
    csvs = []
    for seed in (2, 3, 4):
        path = tmp_path / f"seed{seed}.csv"
        write_csv(path, generate(40, list_seed(seed, 40)))
        csvs.append(path)
    c = [_key(d) for d in _c_sweep(_host(nets), csvs)]
    assert c == _py_sweep(nets, csvs)


def test_several_boards_equal_python(tmp_path: Path) -> None:
    """Two PCBs: MORE_TO_DO is refilled by the host after each feeding, in C as in Python."""
    need("gcc")
    from pnl.runtime.robot.components import generate, list_seed, write_csv
    from pnl.runtime.robot.run import run_robot

    nets = _nets()
    comps = generate(25, list_seed(5, 25))
    path = tmp_path / "boards.csv"
    write_csv(path, comps)
    exe = _host(nets)
    for robot, sd in ((1, 0), (3, 2)):
        res = subprocess.run(
            [str(exe), "run", str(robot), str(path), str(sd), "2"],
            capture_output=True,
            text=True,
            timeout=60,
        )
        c = json.loads(res.stdout)
        py = run_robot(nets[robot], comps, sd if robot == 3 else None, pcbs=2)
        assert (c["steps"], c["completed"], c["placed"], c["firings"]) == (
            py.steps,
            py.completed,
            py.placed,
            py.firings,
        )
        assert c["completed"] and c["placed"] == 50


def test_c_host_reports_bad_files(tmp_path: Path) -> None:
    need("gcc")
    exe = _host(_nets())
    bad = tmp_path / "bad.csv"
    bad.write_text("feeder,x,y\n99,100,100\n")
    res = subprocess.run([str(exe), "run", "3", str(bad), "0"], capture_output=True, text=True)
    assert res.returncode == 2 and "bad.csv:2: bad component record" in res.stderr
    res = subprocess.run(
        [str(exe), "run", "3", str(tmp_path / "none.csv")], capture_output=True, text=True
    )
    assert res.returncode == 2 and "cannot read" in res.stderr
