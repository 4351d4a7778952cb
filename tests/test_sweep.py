"""Sweeps: identical tables in process, on a LocalCluster and on a separate Dask cluster
(also when a worker dies); resuming an interrupted sweep; what invalidates stored runs;
grid axes over host settings and model parameters."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from builders import three_robots, write_experiment

import pnl
from pnl.runtime.robot.facade import load_experiment, run_experiment, to_csv

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models" / "dual_arm"

TINY = """
name = "tiny"
host = "dual-arm-robot"
seeds = "1-3"

[components]
counts = [10]
""" + three_robots("[0, 3]")
_write = write_experiment


@pytest.fixture(scope="module")
def reference(tmp_path_factory: pytest.TempPathFactory) -> str:
    """The tiny sweep's table, in process, without a store."""
    f = _write(tmp_path_factory.mktemp("ref"), TINY)
    return to_csv(run_experiment(load_experiment(f, pnl.load)))


def test_in_process_and_local_cluster_give_the_same_table(tmp_path: Path, reference: str) -> None:
    pytest.importorskip("dask.distributed")
    exp = load_experiment(_write(tmp_path, TINY), pnl.load)
    result = run_experiment(exp, workers=2)
    assert result.workers == "LocalCluster of 2" and result.ran == 12
    assert to_csv(result) == reference


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@pytest.fixture
def cluster() -> Iterator[tuple[str, list[subprocess.Popen[bytes]]]]:
    """A Dask scheduler and two workers (no nanny: a killed worker stays dead), each a
    separate process on 127.0.0.1."""
    pytest.importorskip("dask.distributed")
    from dask.distributed import Client

    port = _free_port()
    addr = f"tcp://127.0.0.1:{port}"
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    dask = [sys.executable, "-m", "dask"]
    procs = [
        subprocess.Popen(
            [*dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
            **quiet,
        )
    ]
    try:
        for _ in range(2):
            procs.append(
                subprocess.Popen(
                    [
                        *dask,
                        "worker",
                        addr,
                        "--nthreads",
                        "1",
                        "--no-nanny",
                        "--no-dashboard",
                        "--host",
                        "127.0.0.1",
                    ],
                    **quiet,
                )
            )
        with Client(addr, timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
        yield addr, procs
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


@pytest.mark.slow
def test_separate_scheduler_and_workers_give_the_same_table(
    tmp_path: Path, reference: str, cluster: tuple[str, list[subprocess.Popen[bytes]]]
) -> None:
    addr, procs = cluster
    exp = load_experiment(_write(tmp_path, TINY), pnl.load)
    result = run_experiment(exp, scheduler=addr)
    assert result.workers == f"scheduler {addr}" and result.failures == []
    assert to_csv(result) == reference

    # a worker killed during the sweep: its runs go to the other one, the table is the same
    worker = procs[1]
    killed: list[int] = []

    def kill_after_first(done: int, failed: int, total: int) -> None:
        if done >= 1 and not killed:
            os.kill(worker.pid, signal.SIGKILL)
            killed.append(done)

    again = run_experiment(exp, scheduler=addr, progress=kill_after_first)
    assert killed == [1] and worker.wait(timeout=10) == -signal.SIGKILL
    assert again.failures == [] and again.ran == 12
    assert to_csv(again) == reference


def test_an_interrupted_sweep_resumes_with_the_missing_runs_only(
    tmp_path: Path, reference: str
) -> None:
    exp = load_experiment(_write(tmp_path, TINY), pnl.load)
    out = tmp_path / "out"

    def interrupt_after_5(done: int, failed: int, total: int) -> None:
        if done == 5:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_experiment(exp, out_dir=out, progress=interrupt_after_5)
    assert len(list((out / "runs").glob("*.json"))) == 5
    result = run_experiment(exp, out_dir=out)
    assert (result.reused, result.ran) == (5, 7)
    assert to_csv(result) == reference
    # nothing left to run
    assert run_experiment(exp, out_dir=out).ran == 0


def test_a_changed_file_or_model_invalidates_only_its_runs(tmp_path: Path) -> None:
    models = tmp_path / "models"
    models.mkdir()
    for name in ("robot1.pnl", "robot2.pnl", "robot3.pnl", "arm.pnl"):
        shutil.copy(MODELS / name, models / name)
    out = tmp_path / "out"
    text = TINY.replace('seeds = "1-3"', 'seeds = "1-2"')
    f = _write(tmp_path, text, models)
    assert run_experiment(load_experiment(f, pnl.load), out_dir=out).ran == 8
    # one more safety distance and a robot renamed: only the new SD runs
    f = _write(
        tmp_path, text.replace("[0, 3]", "[0, 3, 5]").replace('"in-turns"', '"robot 2"'), models
    )
    assert run_experiment(load_experiment(f, pnl.load), out_dir=out).ran == 2
    # a comment in a model changes nothing; a delay changes that model's runs only
    robot2 = models / "robot2.pnl"
    robot2.write_text("// a comment\n" + robot2.read_text())
    assert run_experiment(load_experiment(f, pnl.load), out_dir=out).ran == 0
    arm = models / "arm.pnl"
    src = arm.read_text()
    start = src.index("subnet InTurnsArm")
    arm.write_text(src[:start] + src[start:].replace("delay 1", "delay 2", 1))
    assert run_experiment(load_experiment(f, pnl.load), out_dir=out).ran == 2  # robot 2 only
    # another version of the simulator or the host: everything again
    from pnl.runtime.robot import sweep

    sweep.code_digest()
    old = sweep._CODE[0]
    sweep._CODE[0] = "another version"
    try:
        assert run_experiment(load_experiment(f, pnl.load), out_dir=out).ran == 10
    finally:
        sweep._CODE[0] = old


def test_grid_axes_over_model_parameters_and_host_settings(tmp_path: Path) -> None:
    text = (
        TINY.replace('seeds = "1-3"', "seed = 2")
        + """
[[grid]]
pick_time = [1, 4]
[[grid]]
retreat = [0, 4]
[[grid]]
pcb_width = [20]

[paper]
"in-turns" = 0.75
"""
    )
    exp = load_experiment(_write(tmp_path, text), pnl.load)
    assert exp.axes == ("pick_time", "retreat", "pcb_width")
    assert len(exp.points) == 5 and dict(exp.paper) == {"in-turns": 0.75}
    result = run_experiment(exp, out_dir=tmp_path / "out")
    rows = result.rows
    # (pick_time 1, retreat default) and (pick_time default, retreat 0) are the same runs;
    # the retreat determines only the in-turns runs, the others at retreat 4 are run once
    assert len(rows) == 4 * 4 and result.ran == 16 - 3

    def steps(robot: str, **kw: int) -> int:
        return next(
            r["steps"]
            for r in rows
            if r["robot"] == robot and all(r[k] == v for k, v in kw.items())
        )

    base = {"pick_time": 1, "retreat": 0, "pcb_width": 38}
    # one arm, 10 components: every pick and place takes 3 units more
    assert steps("one-arm", **{**base, "pick_time": 4}) == steps("one-arm", **base) + 10 * 3
    # the retreat moves only the in-turns robot
    assert steps("one-arm", **{**base, "retreat": 4}) == steps("one-arm", **base)
    assert steps("in-turns", **{**base, "retreat": 4}) > steps("in-turns", **base)
    # a narrower board: shorter legs for the one-arm robot
    assert steps("one-arm", **{**base, "pcb_width": 20}) < steps("one-arm", **base)
    assert all(r["completed"] and r["collisions"] == 0 for r in rows)
    from pnl.runtime.robot.facade import format_table, write_outputs

    assert "paper in-turns 0.75: ours " in format_table(result)

    written = write_outputs(result, tmp_path / "out")
    assert (tmp_path / "out" / "tiny.png").read_bytes()[:4] == b"\x89PNG" and len(written) == 5


def test_progress_bar_only_on_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    from pnl.runtime.robot.progress import sweep_progress

    update, stop = sweep_progress(True)
    assert update is None  # pytest's stderr is no terminal
    monkeypatch.setattr(sys.stderr, "isatty", lambda: True)
    assert sweep_progress(False)[0] is None
    update, stop = sweep_progress(True)
    assert update is not None
    update(2, 0, 10)  # two found in the store
    update(5, 1, 10)
    stop()


def test_cli_interrupted_keeps_the_runs_and_says_so(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    import pnl.commands.experiment as command
    from pnl.cli import main

    def interrupted(*args: object, **kw: object) -> None:
        raise KeyboardInterrupt

    monkeypatch.setattr(command, "run_experiment", interrupted)
    f = _write(tmp_path, TINY)
    assert main(["experiment", str(f), "--out", str(tmp_path / "o"), "--no-progress"]) == 130
    assert "the same command resumes" in capsys.readouterr().err
