"""``pnlc verify`` on the robot models: the verdicts recorded in docs/robot.md."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pnl.cli import main

MODELS = Path(__file__).resolve().parent.parent / "models" / "dual_arm"


def _verify(name: str, capsys: pytest.CaptureFixture[str]) -> dict:  # type: ignore[type-arg]
    main(["verify", "--no-progress", "--format", "json", str(MODELS / name)])
    doc: dict = json.loads(capsys.readouterr().out)  # type: ignore[type-arg]
    return doc


@pytest.mark.parametrize("name", ["robot1.pnl", "robot2.pnl", "robot2_zones.pnl"])
def test_bounded_and_deadlock_free(name: str, capsys: pytest.CaptureFixture[str]) -> None:
    doc = _verify(name, capsys)
    assert doc["complete"]
    assert doc["bounded"]["status"] == "holds"
    assert doc["deadlock_free"]["status"] == "holds"
    props = {p["name"]: p["status"] for p in doc["properties"]}
    assert props["no_deadlock"] == "holds" and props["controller_safe"] == "holds"


def test_in_turns_mutual_exclusion(capsys: pytest.CaptureFixture[str]) -> None:
    doc = _verify("robot2.pnl", capsys)
    props = {p["name"]: p["status"] for p in doc["properties"]}
    assert props["exclusive"] == "holds" and props["one_token"] == "holds"
    zones = _verify("robot2_zones.pnl", capsys)
    props = {p["name"]: p["status"] for p in zones["properties"]}
    assert props["feeder_exclusive"] == "holds" and props["pcb_exclusive"] == "holds"


MANAGER_ALONE = """
import collision;
net ManagerAlone {
    place DONE;
    instance cm = CollisionManager(STOP = DONE);
    property orders_at_most_once: bound cm.HALT_X1 + cm.HALT_Y1 + cm.ARM_1_HOMEWARD
        + cm.HALT_X2 + cm.HALT_Y2 + cm.ARM_2_HOMEWARD <= 4;
}
"""


def test_collision_manager_alone(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The manager with every test free (guards may answer anything): bounded,
    deadlock-free, one stage of its loop at a time, at most four orders at once."""
    f = tmp_path / "manager_alone.pnl"
    f.write_text(MANAGER_ALONE)
    main(["verify", "--no-progress", "--format", "json", str(f)])
    doc = json.loads(capsys.readouterr().out)
    assert doc["complete"] and doc["bounded"]["status"] == "holds"
    assert doc["deadlock_free"]["status"] == "holds"
    props = {p["name"]: p["status"] for p in doc["properties"]}
    assert props == {"cm.one_decision_at_a_time": "holds", "orders_at_most_once": "holds"}
