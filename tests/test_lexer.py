"""The fast lexer gives the parser what Lark's contextual lexer gives it.

On every shipped file the two agree exactly (AST, or errors and their positions).  On
random text, whatever the fast lexer accepts Lark's accepts with the same AST; the
converse does not hold on purpose: Lark's contextual lexer splits ``placeA`` into
``place A`` where no name may stand, the fast lexer reads one word and reports it.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pnl
from pnl.parser import parse
from pnl.span import Source

ROOT = Path(__file__).resolve().parent.parent
FILES = sorted(
    [*ROOT.glob("models/**/*.pnl"), *ROOT.glob("stdlib/*.pnl"), *ROOT.glob("tests/cases/**/*.pnl")]
)


def both(text: str) -> tuple[object, object]:
    out = []
    for reference in (False, True):
        try:
            out.append(parse(Source("x.pnl", text), reference=reference))
        except pnl.PnlError as err:
            # the "expected ..." lists may differ: Lark's lexer omits end-of-file
            out.append([(d.span, d.message.split(", expected")[0]) for d in err.diagnostics])
    return out[0], out[1]


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(ROOT)))
def test_same_ast_or_errors_as_lark(path: Path) -> None:
    text = path.read_bytes().decode("utf-8", errors="replace")
    fast, reference = both(text)
    assert fast == reference


def test_soft_keywords_and_arc_kinds() -> None:
    text = """net N {
        place read = 1, in, mutex;          // keywords used as names where no keyword fits
        transition T: read -> in, 2*mutex inhibit mutex;
        transition U; arc in -o U; arc read -- U; arc U -> mutex;
        property p: invariant read - -in >= 0 and mutex(read, in);
    }"""
    fast, reference = both(text)
    assert fast == reference
    net = pnl.loads(text)
    assert [p.name for p in net.places] == ["read", "in", "mutex"]


WORDS = [
    "net",
    "N",
    "{",
    "}",
    "place",
    "A",
    "=",
    "1",
    "2.5",
    ";",
    "transition",
    "T",
    ":",
    "->",
    "-o",
    "--",
    "-",
    "arc",
    "read",
    "in",
    "*",
    "mutex",
    "(",
    ")",
    ",",
    "<=",
    "==",
    "//x\n",
    "/* y */",
    '"s"',
    "\n",
    "exp",
    "+",
    "delay",
    "$",
    "é",
]


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(WORDS), max_size=40).map(" ".join))
def test_random_text_same_as_lark(text: str) -> None:
    fast, reference = both(text)
    if not isinstance(fast, list):
        assert fast == reference


@settings(max_examples=100, deadline=None)
@given(st.lists(st.sampled_from(WORDS), max_size=40).map("".join))
def test_random_text_without_spaces_same_as_lark(text: str) -> None:
    fast, reference = both(text)
    if not isinstance(fast, list):
        assert fast == reference


def test_glued_keyword_is_one_word() -> None:
    with pytest.raises(pnl.PnlError, match="unexpected 'placeA'"):
        pnl.loads("net N { placeA = 1; }")
