"""One replay (``pnl.firing.replay_sequence``) behind every witness check: the structured
result, the abstraction's rule (``pnl.compiler.analysis.replay``), and ``pnlc verify --replay`` /
``pnlc run --replay`` agreeing on the failing step and the exit code."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

import pnl
import pnl.compiler.analysis.replay as compiler_replay
import pnl.compiler.analysis.verify as verify
from pnl.cli import main
from pnl.firing import (
    NOT_ENABLED,
    UNKNOWN_STEP,
    UnknownStep,
    enabled_transitions,
    fire,
    replay,
    replay_sequence,
)
from pnl.ir import Net

MODEL = """
net Line {
    place ready = 1;
    place slot = 0 capacity 1;
    place done = 0;
    transition MAKE: ready -> ready, slot delay 2;
    transition TAKE: slot -> done;
}
"""


def _net(tmp_path: Path) -> tuple[Net, str]:
    path = tmp_path / "line.pnl"
    path.write_text(MODEL)
    return pnl.load(path), str(path)


def test_the_result_says_which_step_failed_and_why(tmp_path: Path) -> None:
    net, _ = _net(tmp_path)
    ok = replay_sequence(net, ["MAKE", "TAKE", "MAKE"])
    assert ok.ok and ok.failed is None and ok.reason is None and ok.failed_step is None
    assert [m[2] for m in ok.markings] == [0, 0, 1, 1] and len(ok.markings) == 4
    full = replay_sequence(net, ["MAKE", "MAKE", "TAKE"])  # the capacity of slot stops it
    assert (full.failed, full.failed_step, full.reason) == (1, 2, NOT_ENABLED)
    assert full.markings == ((1, 0, 0), (1, 1, 0))
    assert full.detail == "step 2: MAKE is not enabled in {ready: 1, slot: 1}"
    unknown = replay_sequence(net, ["MAKE", "NOPE", "TAKE"])
    assert (unknown.failed, unknown.reason, len(unknown.markings)) == (1, UNKNOWN_STEP, 2)
    assert unknown.detail == "step 2: no such step 'NOPE'"
    with pytest.raises(UnknownStep, match="step 2: no such step"):
        unknown.checked()
    with pytest.raises(ValueError, match="step 2: MAKE is not enabled"):
        replay(net, ["MAKE", "MAKE"])
    assert replay(net, []) == [net.initial_marking()]


def test_every_prefix_of_an_enabled_walk_replays(tmp_path: Path) -> None:
    net, _ = _net(tmp_path)
    m, names = net.initial_marking(), []
    for _ in range(6):  # MAKE, TAKE, MAKE, ...: the first enabled transition each time
        t = net.transitions[enabled_transitions(net, m)[0]]
        names.append(t.name)
        m = fire(t, m)
    r = replay_sequence(net, names)
    assert r.ok and r.markings[-1] == m
    for k in range(len(names)):
        bad = replay_sequence(net, [*names[:k], "TAKE", "TAKE"])
        assert bad.failed is not None and bad.failed >= k
        assert len(bad.markings) == bad.failed + 1
        assert bad.markings[: k + 1] == r.markings[: k + 1]


def test_the_abstraction_rule_splits_timed_transitions(tmp_path: Path) -> None:
    net, _ = _net(tmp_path)
    assert verify.replay is compiler_replay.replay and verify.UnknownStep is UnknownStep
    steps = ["MAKE:start", "MAKE:finish", "TAKE", "MAKE:start"]
    r = compiler_replay.replay_abstract(net, steps)
    assert r.ok and all(len(m) == 3 for m in r.markings)  # the model's places only
    assert r.markings[-1] == (0, 0, 1)  # the ready token is held by the firing in progress
    bad = compiler_replay.replay_abstract(net, ["MAKE:start", "MAKE:start"])
    assert (bad.failed_step, bad.reason) == (2, NOT_ENABLED)
    assert compiler_replay.replay_abstract(net, ["MAKE"]).reason == UNKNOWN_STEP
    untimed = compiler_replay.replay_abstract(net, ["MAKE", "TAKE"], untimed=True)
    assert untimed.ok and untimed.markings[-1] == (1, 0, 1)
    with pytest.raises(UnknownStep):
        verify.replay(net, ["MAKE", "MAKE:finish"], untimed=True)


@pytest.mark.parametrize(
    ("steps", "code", "step"),
    [
        ("MAKE:start,MAKE:finish,TAKE", 0, None),
        ("MAKE:start,MAKE:finish,MAKE:start,MAKE:finish", 1, 3),  # slot is full
        ("MAKE:start,TAKE", 1, 2),
        ("MAKE:start,NOPE:start", 2, 2),
    ],
)
def test_verify_and_run_agree(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], steps: str, code: int, step: int | None
) -> None:
    _, model = _net(tmp_path)
    assert main(["verify", model, "--replay", steps]) == code
    err = capsys.readouterr().err
    assert main(["run", model, "--replay", steps, "--json"]) == code
    out = capsys.readouterr()
    if step is None:
        assert err == "" and json.loads(out.out)["ok"]
    else:
        assert f"replay failed: step {step}:" in err
    if code == 1:
        data = json.loads(out.out)
        assert data["failed_step"] == step and not data["ok"]
        assert f"step {step}:" in data["message"] and "abstraction rule" in data["message"]
    if code == 2:
        assert f"witness step {step}: no such step" in out.err


def test_a_step_list_longer_than_a_file_name(tmp_path: Path) -> None:
    """``--replay`` first tries the argument as a file: a long step list must not fail
    there (ENAMETOOLONG) but be read as steps."""
    _, path = _net(tmp_path)
    steps = ",".join(["MAKE:start", "MAKE:finish", "TAKE"] * 40)  # over 255 characters
    assert len(steps) > 255
    assert main(["verify", path, "--replay", steps]) == 0
