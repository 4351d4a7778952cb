"""The one model loader of the command line: dispatch on the file to its reader.

Every command that reads a model (``check``, ``dot``, ``verify``, ``run``, ``compile``,
``export``) loads it through :func:`load_model`, so they all accept the same inputs:

* ``.pnml`` / ``.xml``: a PNML P/T net through :mod:`pnl.compiler.formats.pnml_read`;
* ``.json``: the compiled IR of ``pnlc compile --target runtime`` through
  :mod:`pnl.irjson_read` (no parser involved);
* anything else: a ``.pnl`` model through the front end (:func:`pnl.load`).

This module belongs to the command layer, the only part of ``pnl`` allowed to import
``pnl.compiler`` and ``pnl.runtime``; it imports them lazily, only for the format it reads.
A file that cannot be read is a :class:`~pnl.diagnostics.PnlError` like any other input error.
"""

from __future__ import annotations

from pnl.diagnostics import Diagnostic, PnlError
from pnl.ir import Net
from pnl.span import Span

PNML_SUFFIXES = (".pnml", ".xml")
IR_SUFFIXES = (".json",)


def model_format(path: str) -> str:
    """``"pnml"``, ``"ir"`` or ``"pnl"``: the reader :func:`load_model` uses for ``path``.

    >>> model_format("a/b.PNML"), model_format("m.json"), model_format("m.pnl")
    ('pnml', 'ir', 'pnl')
    """
    low = path.lower()
    if low.endswith(PNML_SUFFIXES):
        return "pnml"
    if low.endswith(IR_SUFFIXES):
        return "ir"
    return "pnl"


def load_model(path: str, net: str | None = None) -> Net:
    """The model in ``path`` as a flat :class:`Net`, whatever its format.

    ``net`` chooses the root net of a ``.pnl`` file with several; the other formats hold one
    net and ignore it.  Raises :class:`PnlError` for every input error.
    """
    fmt = model_format(path)
    try:
        if fmt == "pnml":
            from pnl.compiler.formats.pnml_read import load_pnml

            pnml: Net = load_pnml(path)
            return pnml
        if fmt == "ir":
            from pnl.irjson_read import load_net_json

            ir: Net = load_net_json(path)
            return ir
        import pnl

        return pnl.load(path, net)
    except OSError as err:
        reason = err.strerror or str(err)
        raise PnlError([Diagnostic(Span(path, 0, 0, 0, 0), f"cannot read: {reason}")]) from None
