"""Component lists: the seeded generator and the CSV files the robots read.

A component is one record of the paper's data file: a feeder (where to pick)
and a placement position on the PCB (x, y in pixels).  The files are CSV with
the header ``feeder,x,y``; positions are pixels on the 10-pixel step grid.

The generator is Python's :class:`random.Random` (Mersenne Twister) seeded
with ``seed``; the lists it produces are stored as CSV, so a run depends on
the file only, never on the generator.

>>> cs = generate(3, seed=7)
>>> len(cs), all(0 <= c.feeder < 38 for c in cs)
(3, True)
>>> generate(3, seed=7) == cs
True
"""

from __future__ import annotations

import csv
import io
import random
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from pnl.fileio import write_text_atomic
from pnl.runtime.robot.geometry import GEOMETRY, STEP_PX, Geometry, Position, px_to_step

HEADER = ("feeder", "x", "y")


class ComponentFileError(ValueError):
    """A component file that cannot be read; the message names file and line."""


@dataclass(frozen=True, slots=True)
class Component:
    feeder: int
    x: int  # placement position on the PCB, pixels
    y: int

    def pick(self, g: Geometry = GEOMETRY) -> Position:
        return g.feeder_xy(self.feeder)

    def place(self) -> Position:
        return (px_to_step(self.x), px_to_step(self.y))


def list_seed(seed: int, count: int) -> int:
    """The generator seed of the list of ``count`` components in experiment seed ``seed``
    (different lists get different seeds, as in the paper)."""
    return seed * 1_000_003 + count


def generate(count: int, seed: int, g: Geometry = GEOMETRY) -> list[Component]:
    """``count`` pseudo-random components: uniform feeder, uniform PCB grid position."""
    if count < 0:
        raise ValueError("count must be >= 0")
    rng = random.Random(seed)
    out = []
    for _ in range(count):
        feeder = rng.randrange(g.feeders)
        x = rng.randint(g.pcb_x[0], g.pcb_x[1]) * STEP_PX
        y = rng.randint(g.pcb_y[0], g.pcb_y[1]) * STEP_PX
        out.append(Component(feeder, x, y))
    return out


def to_csv(components: Sequence[Component]) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(HEADER)
    for c in components:
        w.writerow((c.feeder, c.x, c.y))
    return buf.getvalue()


def write_csv(path: str | Path, components: Sequence[Component]) -> None:
    """Write ``components`` atomically as CSV."""
    write_text_atomic(Path(path), to_csv(components))


def parse_csv(text: str, name: str = "<components>", g: Geometry = GEOMETRY) -> list[Component]:
    """Parse a component file; every bad record is reported as ``name:line: message``."""
    rows = list(csv.reader(io.StringIO(text)))
    if not rows or tuple(c.strip() for c in rows[0]) != HEADER:
        raise ComponentFileError(f"{name}:1: expected the header 'feeder,x,y'")
    out: list[Component] = []
    errors: list[str] = []
    for line, row in enumerate(rows[1:], start=2):
        if not row or all(not c.strip() for c in row):
            continue
        try:
            if len(row) != 3:
                raise ValueError(f"expected 3 fields, found {len(row)}")
            feeder, x, y = (int(c.strip()) for c in row)
        except ValueError as err:
            errors.append(f"{name}:{line}: {err}")
            continue
        comp = Component(feeder, x, y)
        if not 0 <= feeder < g.feeders:
            errors.append(f"{name}:{line}: feeder {feeder} is not in 0..{g.feeders - 1}")
        elif not g.on_pcb(comp.place()):
            errors.append(f"{name}:{line}: position ({x}, {y}) px is not on the PCB")
        else:
            out.append(comp)
    if errors:
        raise ComponentFileError("\n".join(errors))
    return out


def read_csv(path: str | Path, g: Geometry = GEOMETRY) -> list[Component]:
    """Read a component file (see :func:`parse_csv`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise ComponentFileError(f"{p}: cannot read the component file: {err}") from None
    return parse_csv(text, str(p), g)
