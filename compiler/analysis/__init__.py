"""pnl.compiler.analysis: the model checker.

The untimed abstraction, the explorer and its reductions (stubborn sets, structural
reductions, the state equation), the query engine (CTL, LTL, reachability, upper bounds)
and the verifier's passes.
"""
