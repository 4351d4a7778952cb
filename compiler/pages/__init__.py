"""pnl.compiler.pages: the web pages that animate runs and witnesses (``pnlc animate``),
with the trace-to-marking replay they draw."""
