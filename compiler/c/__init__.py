"""pnl.compiler.c: the C back end.

The C view of a net, its Jinja2 templates and the generator (the hand-written support
files are in ``runtime/c/``).
"""
