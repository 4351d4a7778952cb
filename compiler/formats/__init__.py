"""pnl.compiler.formats: PNML in and out, MCC property files and answers, DOT, and the
``.pnl`` writer."""
