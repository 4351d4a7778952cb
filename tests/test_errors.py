"""Every kind of bad input gives ``file:line:col: error: ...`` + line + caret, exit 2.

Each file in ``tests/cases/errors/`` carries its expected diagnostics in
``// expect: LINE:COL: message`` comments; all of them must be reported in
one run (all errors of a stage at once), and nothing else.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

import pnl
from pnl.cli import main

CASES = sorted((Path(__file__).parent / "cases" / "errors").glob("*.pnl"))
EXPECT = re.compile(rb"// expect: (\d+):(\d+): (.*)")


def expectations(path: Path) -> list[tuple[int, int, str]]:
    return [
        (int(m.group(1)), int(m.group(2)), m.group(3).decode().strip())
        for m in EXPECT.finditer(path.read_bytes())
    ]


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_error_case(path: Path) -> None:
    expected = expectations(path)
    assert expected, f"{path} has no expectations"
    with pytest.raises(pnl.PnlError) as info:
        pnl.load(str(path))
    got = [(d.span.line, d.span.col, d.message) for d in info.value.diagnostics]
    assert len(got) == len(expected), f"got {got}"
    for (line, col, msg), (gl, gc, gmsg) in zip(sorted(expected), sorted(got), strict=True):
        assert (gl, gc) == (line, col), f"{gmsg!r} at {gl}:{gc}, expected {line}:{col}"
        assert gmsg.startswith(msg), f"{gmsg!r} does not start with {msg!r}"


def test_rendered_format_has_line_and_caret() -> None:
    path = Path(__file__).parent / "cases" / "errors" / "undefined.pnl"
    with pytest.raises(pnl.PnlError) as info:
        pnl.load(str(path))
    text = info.value.render()
    first = text.splitlines()[:3]
    assert re.match(r".*undefined\.pnl:3:22: error: undefined place 'Bee'", first[0])
    assert first[1].strip() == "transition T: A, Bee -> C;"
    assert first[2].index("^") - first[1].index("t") == first[1].strip().index("Bee")
    assert "~~" in first[2]  # the caret underlines the whole name


@pytest.mark.parametrize("path", CASES, ids=lambda p: p.stem)
def test_cli_exit_code_2_and_no_traceback(path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    # `check` accepts a file of subnets only (a library); drawing needs a root net
    command = "dot" if path.stem == "noroot" else "check"
    assert main([command, str(path)]) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err
    for line, col, _ in expectations(path):
        assert f"{path}:{line}:{col}: error: " in err


def test_missing_file_is_a_clear_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "does/not/exist.pnl"]) == 2
    err = capsys.readouterr().err
    assert "does/not/exist.pnl:1:1: error: cannot read file" in err


def test_nul_bytes_are_not_text(tmp_path: Path) -> None:
    f = tmp_path / "x.pnl"
    f.write_bytes(b"net N {}\n\0\0")
    with pytest.raises(pnl.PnlError, match="not a text file"):
        pnl.load(str(f))


def test_unknown_net_selection(tmp_path: Path) -> None:
    f = tmp_path / "two.pnl"
    f.write_text("net A { place X; }\nnet B { place Y; }\n")
    with pytest.raises(pnl.PnlError, match="several root nets"):
        pnl.load(str(f))
    assert pnl.load(str(f), net="B").name == "B"
    with pytest.raises(pnl.PnlError, match="no net named 'C'"):
        pnl.load(str(f), net="C")


def test_pnlc_usage_error_exit_code() -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "pnl.cli", "check"], capture_output=True, text=True, check=False
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
