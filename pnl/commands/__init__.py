"""One module per ``pnlc`` subcommand; see :mod:`pnl.cli`."""
