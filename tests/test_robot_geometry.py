"""The virtual robot's parts on their own: geometry, component files, the independent
checker, the orderings and assignments, the host's guards."""

from __future__ import annotations

from pathlib import Path

import pytest

from pnl.runtime.robot.checker import body, check_states, overlap, swept_overlap
from pnl.runtime.robot.components import (
    Component,
    ComponentFileError,
    generate,
    list_seed,
    parse_csv,
    read_csv,
    to_csv,
    write_csv,
)
from pnl.runtime.robot.geometry import GEOMETRY as G
from pnl.runtime.robot.host import DataFile, RobotHost
from pnl.runtime.robot.strategy import leg, nearest, prepare, split

ROOT = Path(__file__).resolve().parent.parent
MODELS = ROOT / "models" / "dual_arm"


def test_geometry_matches_the_paper_section_4() -> None:
    assert (G.width * 10, G.height * 10) == (500, 280)  # total movable area
    assert (G.shared_right - G.shared_left) * 10 == 420  # shared workspace x
    assert G.thickness * 10 == 60
    assert G.home_gap == 4  # an arm at home is out of the other arm's reach
    assert G.max_reach(2) - G.home_x(1) == G.home_gap
    assert G.home_x(2) - G.max_reach(1) == G.home_gap
    xs = [G.feeder_xy(k)[0] for k in range(G.feeders)]
    assert xs == sorted(xs) and G.shared_left <= xs[0] and xs[-1] <= G.shared_right
    with pytest.raises(ValueError):
        G.feeder_xy(38)


def test_generator_is_seeded_and_stays_on_the_pcb() -> None:
    a, b = generate(300, 5), generate(300, 5)
    assert a == b and a != generate(300, 6)
    assert all(G.on_pcb(c.place()) and 0 <= c.feeder < 38 for c in a)
    assert len({c.feeder for c in a}) > 30  # all over the feeder bank


def test_stored_lists_are_the_generator_output() -> None:
    for n in (100, 200, 300):
        stored = read_csv(MODELS / f"components_{n}.csv")
        assert stored == generate(n, list_seed(1, n))


def test_csv_round_trip_and_errors(tmp_path: Path) -> None:
    comps = generate(20, 3)
    f = tmp_path / "c.csv"
    write_csv(f, comps)
    assert read_csv(f) == comps
    assert parse_csv(to_csv(comps)) == comps
    with pytest.raises(ComponentFileError, match="header"):
        parse_csv("a,b,c\n1,2,3\n", "x.csv")
    with pytest.raises(ComponentFileError) as err:
        parse_csv("feeder,x,y\n1,100,100\n99,100,100\n1,zz,3\n1,1000,100\n", "x.csv")
    text = str(err.value)
    assert "x.csv:3: feeder 99" in text and "x.csv:4:" in text and "x.csv:5:" in text
    with pytest.raises(ComponentFileError, match="cannot read"):
        read_csv(tmp_path / "missing.csv")


def test_checker_counts_overlaps_not_touching() -> None:
    # tips at the same x, arms 6 steps apart in y: they touch, no collision
    assert not overlap(body(G, 1, (20, 10)), body(G, 2, (20, 16)))
    assert overlap(body(G, 1, (21, 10)), body(G, 2, (20, 15)))
    rep = check_states([(0, (0, 14), (50, 14)), (3, (25, 14), (24, 14)), (4, (25, 14), (30, 14))])
    assert (rep.states, rep.collisions, rep.first) == (3, 1, 3)
    rep = check_states([(0, (47, 14), (50, 14))])  # arm 1 beyond its reach
    assert rep.out_of_range == 1 and not rep.ok


def test_nearest_and_split() -> None:
    comps = generate(60, 9)
    tour = nearest(comps, G.start(1))
    assert sorted(tour, key=id) == sorted(comps, key=id) or sorted(map(repr, tour)) == sorted(
        map(repr, comps)
    )

    # the greedy tour's approach legs are not longer than the file order's
    def approach(seq: list[Component]) -> int:
        here, total = G.start(1), 0
        for c in seq:
            total += leg(here, c.pick())
            here = c.place()
        return total

    assert approach(tour) < approach(comps)
    halves = split(comps)
    assert len(halves[1]) == 30 and len(halves[2]) == 30
    mean1 = sum(c.pick()[0] + c.place()[0] for c in halves[1]) / 30
    mean2 = sum(c.pick()[0] + c.place()[0] for c in halves[2]) / 30
    assert mean1 < mean2
    per_arm = prepare(comps, "nearest", "split")
    assert isinstance(per_arm, dict) and sum(len(v) for v in per_arm.values()) == 60
    with pytest.raises(ValueError):
        prepare(comps, "sorted")


def _host(p1: tuple[int, int], p2: tuple[int, int], sd: int, **kw: bool) -> RobotHost:
    f = DataFile([], "END_OF_FILE")
    h = RobotHost({1: f, 2: f}, sd=sd, **kw)
    for a, p in ((1, p1), (2, p2)):
        arm = h.arms[a]
        arm.x, arm.y = p
        arm.tx, arm.ty = p
    return h


def test_collision_tests_are_the_papers() -> None:
    h = _host((20, 10), (23, 10), sd=2)  # DX = 3 > SD
    assert h.no_collision()
    h = _host((20, 10), (22, 10), sd=2)  # DX = SD, DY < SD: x-collision
    assert not h.no_collision() and h.x_collision()
    h = _host((20, 10), (21, 18), sd=2)  # DX < SD, DY = SD: y-collision
    assert not h.no_collision() and not h.x_collision()
    h = _host((20, 10), (21, 19), sd=2)  # DY = 3 > SD
    assert h.no_collision()


def test_x_margin_is_capped_by_the_home_gap() -> None:
    # arm 2 at home, arm 1 at the far edge of the shared space: DX = 4 (the home gap)
    h = _host((46, 14), (50, 14), sd=7)
    assert h.sd_x == 4 and not h.no_collision() and h.x_collision()
    naive = _host((46, 14), (50, 14), sd=7, cap_x_margin=False)
    assert naive.sd_x == 7 and not naive.x_collision()  # a "y-collision" nobody can solve


def test_priority_and_approach_guards() -> None:
    h = _host((20, 10), (22, 10), sd=2)
    h.arms[1].tx, h.arms[2].tx = 25, 10  # arm 1: 5 to go, arm 2: 12 to go
    assert h.x_deadlock() and h.closer(1) and not h.closer(2)
    h.arms[1].tx = 8  # arm 1 wants homeward: no deadlock
    assert not h.x_deadlock()
    h.arms[1].tx, h.arms[2].tx = 32, 10  # both 12 to go: nobody is strictly closer
    assert not h.closer(1) and not h.closer(2)
    h = _host((20, 10), (21, 18), sd=2)
    h.arms[1].ty = 20  # arm 1 moves down towards arm 2
    h.arms[2].ty = 0  # arm 2 moves up towards arm 1
    assert h.y_approaching(1) and h.y_approaching(2)
    h.arms[2].ty = 26
    assert not h.y_approaching(2)


def test_swept_check_sees_corners_cut_between_steps() -> None:
    # arm 1 steps homeward out of the x-overlap while arm 2 steps into the y-overlap:
    # both end states only touch, but half-way they overlap
    states = [(0, (21, 10), (20, 16)), (1, (20, 10), (20, 15))]
    assert check_states(states).collisions == 0 and check_states(states).swept == 1
    assert swept_overlap(G, (21, 10), (20, 16), (20, 10), (20, 15))
    assert not swept_overlap(G, (20, 10), (20, 16), (20, 10), (20, 15))  # only touching
    assert not swept_overlap(G, (10, 14), (12, 14), (11, 14), (11, 14))  # tips meet


def test_second_test_sees_the_step_in_progress() -> None:
    """The corner above, from the manager's side: arm 1 has stepped homeward out of the
    x-overlap in its turn; the test before arm 2's turn must still call it a y-collision
    (DX at both ends of arm 1's step), so arm 2, approaching in y, is halted in y."""
    h = _host((21, 10), (20, 16), sd=0)
    h.arms[2].ty = 8  # arm 2 moves up towards arm 1
    assert not h.no_collision() and not h.x_collision()  # test 1: a y-collision
    h.step_x(1, -1)  # arm 1's turn: out of the x-overlap, at (20, 10) one unit later
    assert (h.dx(), h.swept_dx()) == (0, -1)
    assert not h.no_collision() and not h.x_collision() and h.y_approaching(2)  # test 2
    # a step started at an earlier instant is over: DX is the position's again
    h._now = lambda: 1
    assert h.swept_dx() == 0 and h.x_collision()
    # retreating from DX = 0 is no x-overlap at either end: the other arm may reach out
    h = _host((21, 10), (21, 16), sd=0)
    h.step_x(1, -1)
    assert h.swept_dx() == 0 and h.no_collision()
