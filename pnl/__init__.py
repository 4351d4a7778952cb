"""pnl: timed, hierarchical Petri nets with inhibitor arcs.

The facade: :func:`load` a ``.pnl`` file (or :func:`loads` its text) and get
one flat :class:`~pnl.ir.Net`, the IR every later stage consumes.
"""

from __future__ import annotations

from pnl.diagnostics import PnlError
from pnl.ir import Net

__all__ = ["Net", "PnlError", "load", "loads"]
__version__ = "0.1.0"


def load(path: str, net: str | None = None) -> Net:
    """Parse, resolve and elaborate the ``.pnl`` file at ``path``.

    Raises :class:`PnlError` with every error of the failing stage.
    """
    from pnl.frontend import load_file

    return load_file(path, net)


def loads(text: str, name: str = "<string>", net: str | None = None) -> Net:
    """Like :func:`load` for source text; ``name`` is used in diagnostics."""
    from pnl.frontend import load_text

    return load_text(text, name, net)
