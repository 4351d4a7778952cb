"""pnl.runtime: the timed interpreter of the Net IR, its clock, PRNG and traces.

Never imports :mod:`pnl.compiler` nor the parser.
"""
