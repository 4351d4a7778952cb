"""What the process holds: its resident set size, for the explorer's memory budget.

The budget of ``pnlc verify --max-memory`` bounds the memory the process gains while it
explores (stored markings, the index, edges, and the temporaries of each step), measured
as growth of the peak resident set size over its value when the exploration starts, so that the
peak stays within the budget plus the interpreter's baseline.

>>> rss_bytes() > 0 and peak_rss_bytes() > 0
True
"""

from __future__ import annotations

import os
import resource

_PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096


def rss_bytes() -> int:
    """The current resident set size in bytes (``/proc/self/statm``; where there is no
    ``/proc``, the peak resident size so far, which is never smaller)."""
    try:
        with open("/proc/self/statm", "rb") as fh:
            return int(fh.read().split()[1]) * _PAGE
    except (OSError, ValueError, IndexError):
        return peak_rss_bytes()


def peak_rss_bytes() -> int:
    """The largest resident set size of the process so far, in bytes: ``VmHWM`` of
    ``/proc/self/status`` (since the program started: ``getrusage``'s ``ru_maxrss`` keeps the
    peak of the parent a process was forked from), else ``getrusage``."""
    try:
        with open("/proc/self/status", "rb") as fh:
            for line in fh:
                if line.startswith(b"VmHWM:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return int(peak) * (1 if os.uname().sysname == "Darwin" else 1024)
