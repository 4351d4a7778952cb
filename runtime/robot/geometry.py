"""The virtual robot's geometry (paper, section 4), in steps of 10 pixels.

The paper's length unit is a pixel and one arm step is 10 pixels, so every
position here is an integer number of steps (``px = 10 * step``):

* total movable area: x = 500 px (0..50 steps), y = 280 px (0..28 steps);
* shared workspace (PCB and the feeder block's picking zone): x = 420 px, the
  middle of the movable area (steps 4..46); the 40 px on each side are the
  arms' private home areas;
* arm 1 rides on a base at the left edge and reaches out to the right, arm 2
  mirrors it from the right edge.  An arm is a bar from its base to its tip
  (the gripper), 60 px thick (6 steps), centred on the arm's y;
* home (minimum reach-out) is x = 0 for arm 1 and x = 50 for arm 2; the
  farthest reach is the far edge of the shared workspace (46 resp. 4), so an
  arm at home is outside the other arm's reach (the paper's assumption 2);
* 38 feeders along the top of the shared workspace, picked at y = 20 px;
  the PCB below them: x 60..440 px, y 80..260 px.

``DX`` is the gap between the two tips in x (arm 2's tip minus arm 1's tip),
``DY`` the gap between the arms' borders in y; both are negative when the
arms overlap in that direction.  They collide iff ``DX < 0 and DY < 0``.

>>> g = GEOMETRY
>>> g.home_x(1), g.home_x(2), g.max_reach(1), g.max_reach(2)
(0, 50, 46, 4)
>>> g.feeder_xy(0), g.feeder_xy(37)
((5, 2), (45, 2))
>>> g.dx((10, 14), (10, 14)), g.dy((10, 14), (10, 20))
(0, 0)
"""

from __future__ import annotations

from dataclasses import dataclass

STEP_PX = 10  # one arm step, in pixels

Position = tuple[int, int]  # (x, y) in steps


def px_to_step(value: float) -> int:
    """A pixel coordinate rounded to the nearest step (halves round up)."""
    return int(value / STEP_PX + 0.5)


@dataclass(frozen=True, slots=True)
class Geometry:
    width: int = 50  # movable area, steps
    height: int = 28
    shared_left: int = 4  # shared workspace x range, steps
    shared_right: int = 46
    thickness: int = 6  # arm thickness in y, steps
    feeders: int = 38
    feeder_y: int = 2  # pick line of the feeder block
    pcb_x: tuple[int, int] = (6, 44)  # PCB placement area, steps (inclusive)
    pcb_y: tuple[int, int] = (8, 26)
    start_y: int = 14  # both arms start at home, at mid height

    # ----------------------------------------------------------- arms
    def home_x(self, arm: int) -> int:
        return 0 if arm == 1 else self.width

    def max_reach(self, arm: int) -> int:
        return self.shared_right if arm == 1 else self.shared_left

    @property
    def home_gap(self) -> int:
        """Clearance between an arm at home and the other arm's farthest reach."""
        return self.shared_left

    def outward(self, arm: int) -> int:
        """+1 when reaching out increases x (arm 1), -1 otherwise (arm 2)."""
        return 1 if arm == 1 else -1

    def start(self, arm: int) -> Position:
        return (self.home_x(arm), self.start_y)

    def boundary_x(self, arm: int) -> int:
        """The x of an arm's tip that is just out of the shared workspace."""
        return self.shared_left if arm == 1 else self.shared_right

    def in_reach(self, arm: int, pos: Position) -> bool:
        x, y = pos
        lo, hi = sorted((self.home_x(arm), self.max_reach(arm)))
        return lo <= x <= hi and 0 <= y <= self.height

    # ----------------------------------------------------------- addresses
    def feeder_xy(self, feeder: int) -> Position:
        """The pick address of feeder ``0 .. feeders-1`` (centres spread over the shared x)."""
        if not 0 <= feeder < self.feeders:
            raise ValueError(f"feeder {feeder} out of range 0..{self.feeders - 1}")
        span = (self.shared_right - self.shared_left) * STEP_PX
        centre = self.shared_left * STEP_PX + span * (feeder + 0.5) / self.feeders
        return (px_to_step(centre), self.feeder_y)

    def on_pcb(self, pos: Position) -> bool:
        x, y = pos
        return self.pcb_x[0] <= x <= self.pcb_x[1] and self.pcb_y[0] <= y <= self.pcb_y[1]

    # ----------------------------------------------------------- distances
    def dx(self, p1: Position, p2: Position) -> int:
        """Gap in x between arm 1's tip ``p1`` and arm 2's tip ``p2``."""
        return p2[0] - p1[0]

    def dy(self, p1: Position, p2: Position) -> int:
        """Gap in y between the borders of the two arms."""
        return abs(p1[1] - p2[1]) - self.thickness


GEOMETRY = Geometry()
