"""pnl.compiler: consumers of the Net IR that analyse or translate it, by concern.

* :mod:`pnl.compiler.analysis`: the model checker (``pnlc verify``);
* :mod:`pnl.compiler.c`: the C back end (``pnlc compile``);
* :mod:`pnl.compiler.formats`: PNML, MCC files, DOT, the ``.pnl`` writer;
* :mod:`pnl.compiler.pages`: the pages of ``pnlc animate``.

Never imports :mod:`pnl.runtime`.
"""
