"""C text: identifiers, comments and literals made from the names and numbers of a net.

>>> c_ident("arm1.motion.X-STEP"), comment_text("a */ b")
('arm1__motion__X_STEP', 'a * / b')
"""

from __future__ import annotations

import os
import re

from pnl.span import NO_SPAN, Span


def c_ident(name: str) -> str:
    """A C identifier fragment for a qualified name: dots become ``__``.

    >>> c_ident("arm1.motion.X-STEP")
    'arm1__motion__X_STEP'
    """
    out = re.sub(r"[^A-Za-z0-9_]", "_", name.replace(".", "__"))
    return out if out and not out[0].isdigit() else "_" + out


def comment_text(text: str) -> str:
    """Text safe inside a C block comment."""
    return text.replace("*/", "* /").replace("/*", "/ *").replace("\n", " ")


def c_string(text: str) -> str:
    """A C string literal of ``text`` (ASCII escapes only)."""
    out = ['"']
    for ch in text:
        o = ord(ch)
        if ch in '"\\':
            out.append("\\" + ch)
        elif 32 <= o < 127 and ch != "?":
            out.append(ch)
        else:
            for byte in ch.encode("utf-8"):
                out.append(f"\\{byte:03o}")
    out.append('"')
    return "".join(out)


def c_double(x: float) -> str:
    """A C double literal that reads back to exactly ``x``."""
    text = repr(float(x))
    if "e" not in text and "." not in text and "inf" not in text and "nan" not in text:
        text += ".0"
    return text


def where(span: Span) -> str:
    """``model.pnl:12`` (the base name keeps generated files machine-independent)."""
    if span == NO_SPAN or span.line < 1:
        return "<builtin>"
    return f"{os.path.basename(span.file)}:{span.line}"
