"""Every shipped model checks and draws; the small ones have IR and DOT golden files."""

from __future__ import annotations

import os
import shutil
from collections.abc import Callable
from pathlib import Path

import pytest

import pnl
from pnl.cli import main
from pnl.compiler.formats.dot import render, to_dot
from pnl.dump import dump
from pnl.frontend import is_library

ROOT = Path(__file__).resolve().parent.parent
MODELS = sorted((ROOT / "models").rglob("*.pnl"))
SMALL = sorted((ROOT / "models").glob("*.pnl"))
STDLIB = sorted((ROOT / "stdlib").glob("*.pnl"))
GOLDEN = Path(__file__).parent / "golden"


@pytest.fixture(autouse=True)
def _in_root(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)  # origins in goldens are relative to the repo root


def rel(p: Path) -> str:
    return os.path.relpath(p, ROOT)


@pytest.mark.parametrize("path", MODELS, ids=rel)
def test_every_model_checks_and_draws(path: Path, tmp_path: Path) -> None:
    assert main(["check", "-q", rel(path)]) == 0
    if is_library(path):
        return  # subnets only: nothing to draw without a root net
    out = tmp_path / "net.dot"
    assert main(["dot", rel(path), "-o", str(out)]) == 0
    assert out.read_text().startswith("digraph")
    assert main(["dot", "--flat", rel(path), "-o", str(out)]) == 0


@pytest.mark.parametrize("path", SMALL, ids=rel)
def test_ir_golden(path: Path, golden: Callable[[Path, str], None]) -> None:
    golden(GOLDEN / "ir" / (path.stem + ".txt"), dump(pnl.load(rel(path))) + "\n")


@pytest.mark.parametrize("path", SMALL, ids=rel)
def test_dot_golden(path: Path, golden: Callable[[Path, str], None]) -> None:
    net = pnl.load(rel(path))
    golden(GOLDEN / "dot" / (path.stem + ".dot"), to_dot(net))
    golden(GOLDEN / "dot" / (path.stem + ".flat.dot"), to_dot(net, flat=True))


def test_dot_notation() -> None:
    text = to_dot(pnl.load("models/pcb_assembly.pnl"))
    assert 'label="●"' in text  # the initial token of OK_TO_ASSEMBLY
    assert "arrowhead=odot" in text  # inhibitor arcs
    assert "arrowhead=empty" in text  # the hollow arrow of the host input END_OF_FILE
    assert "cluster_MOVING" in text  # the substitution transition's subnet
    assert "fillcolor=black" in text  # immediate transitions are bars
    assert "dir=none style=dashed" in text  # read arcs
    flat = to_dot(pnl.load("models/pcb_assembly.pnl"), flat=True)
    assert "cluster_" not in flat and "MOVING.MOVE" in flat


def test_weights_label_arcs() -> None:
    text = to_dot(pnl.load("models/producer_consumer.pnl"))
    assert "label=2" in text and "label=3" in text


@pytest.mark.parametrize("path", STDLIB, ids=rel)
def test_stdlib_modules_parse(path: Path) -> None:
    net = pnl.loads(f"import {path.stem};\nnet Empty {{ place X; }}\n", "use.pnl")
    assert net.name == "Empty"


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz 'dot' is not installed")
@pytest.mark.parametrize("suffix", [".svg", ".png"])
def test_render_with_dot_binary(tmp_path: Path, suffix: str) -> None:
    out = tmp_path / ("net" + suffix)
    render(pnl.load("models/philosophers.pnl"), out)
    data = out.read_bytes()
    assert data.startswith(b"<?xml") or data.startswith(b"\x89PNG")


def test_unknown_format_is_usage_error(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["dot", "models/philosophers.pnl", "-o", str(tmp_path / "x.bmp")]) == 2
    assert "unknown output format" in capsys.readouterr().err
