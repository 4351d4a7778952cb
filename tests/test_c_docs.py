"""The embedding example of ``docs/c.md`` is real: it is built with the strict flags and its
output is the one the document shows."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

from test_c_harness import ROOT, build, need

import pnl
from pnl.compiler.c.cgen import generate_c

DOC = ROOT / "docs" / "c.md"


def _examples() -> dict[str, str]:
    text = DOC.read_text()
    found = re.findall(r"<!-- example: (\S+) -->\n```[a-z]*\n(.*?)```", text, flags=re.S)
    return dict(found)


def test_embedding_example_builds_and_runs(tmp_path: Path) -> None:
    need("gcc")
    ex = _examples()
    assert set(ex) == {"lamp.pnl", "main.c", "output"}
    model = tmp_path / "lamp.pnl"
    model.write_text(ex["lamp.pnl"])
    files = generate_c(pnl.load(str(model)))
    exe = build(files, ex["main.c"], flags=("-O2",))
    out = subprocess.run([str(exe)], capture_output=True, text=True, timeout=10)
    assert out.returncode == 0
    assert out.stdout == ex["output"]
