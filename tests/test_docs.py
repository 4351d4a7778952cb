"""The examples in docs/language.md run: every ``pnl`` block loads (or fails as it says)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

import pnl
from pnl.dump import dump

ROOT = Path(__file__).resolve().parent.parent
DOC = ROOT / "docs" / "language.md"
README = ROOT / "README.md"
TEXTS = DOC.read_text(encoding="utf-8") + README.read_text(encoding="utf-8")
BLOCKS = re.findall(r"```pnl\n(.*?)```", TEXTS, re.S)
PY_BLOCKS = re.findall(r"```python\n(.*?)```", TEXTS, re.S)


def test_doc_has_examples() -> None:
    assert len(BLOCKS) >= 10


@pytest.mark.parametrize("text", BLOCKS, ids=[f"block{i}" for i in range(len(BLOCKS))])
def test_doc_example(text: str) -> None:
    first = text.splitlines()[0]
    if first.startswith("// error: "):
        with pytest.raises(pnl.PnlError) as info:
            pnl.loads(text, "doc.pnl")
        assert first.removeprefix("// error: ") in info.value.render()
    else:
        net = pnl.loads(text, "doc.pnl")
        assert net.places or net.transitions


def test_dump_example_matches() -> None:
    text = DOC.read_text(encoding="utf-8")
    shown = re.search(r"\$ pnlc check --dump-ir loop.pnl\n(.*?)```", text, re.S)
    assert shown is not None
    loop = BLOCKS[0]
    assert dump(pnl.loads(loop, "loop.pnl")) + "\n" == shown.group(1)


@pytest.mark.parametrize("code", PY_BLOCKS)
def test_python_examples(code: str, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(DOC.parent.parent)
    exec(compile(code, "language.md", "exec"), {})
