"""pnl.compiler: consumers of the Net IR that analyse or translate it (analysis, C, DOT, PNML).

Never imports :mod:`pnl.runtime`.
"""
