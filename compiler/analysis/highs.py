"""The mixed-integer solver (HiGHS through :func:`scipy.optimize.milp`), called with the C
library's standard output silenced: some HiGHS builds print debugging lines from inside
the branch and bound (``HighsMipSolverData::...``), which would corrupt the JSON and text
reports that ``pnlc`` writes to standard output.

>>> import numpy as np
>>> from scipy.optimize import LinearConstraint
>>> res = solve_milp(np.array([-1.0]), constraints=LinearConstraint(np.eye(1), 0, 2.5),
...                  integrality=np.ones(1))
>>> float(res.x[0])
2.0
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from scipy.optimize import OptimizeResult, milp


@contextmanager
def _stdout_silenced() -> Iterator[None]:
    """File descriptor 1 points to the null device inside the block (Python's own
    ``sys.stdout`` is flushed first and keeps its buffer)."""
    try:
        sys.stdout.flush()
        saved = os.dup(1)
    except (OSError, ValueError):  # no file descriptor 1: nothing to silence
        yield
        return
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)
        os.close(null)


def solve_milp(cost: Any, **kwargs: Any) -> OptimizeResult:
    """:func:`scipy.optimize.milp` with the same arguments, its C output silenced."""
    with _stdout_silenced():
        return milp(cost, **kwargs)


__all__ = ["solve_milp"]
