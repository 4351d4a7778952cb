"""The enabling conditions of each transition, as the generated C counts them.

A transition is enabled when every one of its conditions holds; each condition
compares one *quantity* of one place with a threshold ``k``:

* a pre or read arc (their largest weight on a place): ``m[p] >= k``;
* an inhibitor arc of weight ``k``: ``m[p] < k``;
* a capacity: ``m[p] + pending[p] < k`` when ``k - 1`` is the largest total that
  still leaves room for what the transition puts there (``capacity - post + pre``).

The generated C keeps, for every transition of two or more conditions, the count
of those that do not hold (``unmet[rank]``): enabled exactly when it is 0.  A
change of a quantity from ``old`` to ``new`` flips only the conditions whose
threshold lies between them (``min < k <= max``), so a firing touches the
conditions it crosses -- not every transition that reads the place, and never a
transition's other arcs.  A transition with one condition has no count: its bit
follows that condition.  Conditions that can never change are left out: a need
above what the token type holds or a capacity with no room makes the transition
*never* enabled; an inhibitor above it, or a capacity that cannot bind, always holds.

:func:`cross_tables` lays the conditions out for the C table walk: for each place
quantity (*segment* ``2p`` is ``m[p]``, ``2p + 1`` is ``m[p] + pending[p]``) its
*groups* of conditions of one threshold and direction, by threshold.  A group
with few transitions a bitmap word lists their ranks, the counted ones first; the
walk visits them one at a time.  A *dense* one is cut into *runs*, one a word of
the enabled bitmap: the mask of its transitions there, of its one-condition ones,
and the ranks of the counted ones.  When a dense group's condition fails, the walk
clears each run's mask at once (every one of them is disabled) and raises the
counts; when it comes to hold, it lowers the counts and sets, in each run, the bits
of the one-condition transitions and of the counts that reached 0, gathered in a
register: no branch depends on a count, and which counts reach 0 follows the
marking, as likely either way under policy random.  A run with at least two counted
transitions in each *chunk* of eight ranks it touches moves the counts of a chunk
with one 64-bit subtract or add (the counts are bytes, below 0x80), and finds those
that reached 0, or were 0, with a zero test of the bytes; the group's runs by chunks
come first (``run_split``), then those walked one count at a time.

>>> from pnl.build import NetBuilder
>>> b = NetBuilder("c"); _ = b.place("A", 1); _ = b.place("B", capacity=1)
>>> _ = b.transition("T", pre={"A": 1}, post={"B": 1}); _ = b.transition("U", pre={"B": 1})
>>> conds = conditions(b.build(), 255)
>>> [(c.place, c.total, c.k, c.below) for c in conds[0]]
[(0, False, 1, False), (1, True, 1, True)]
>>> x = cross_tables(conds, {0: 0, 1: 1}, 2)
>>> x.grp_start, x.grp_k, x.grp_below, x.ent, x.ent_direct
((0, 1, 1, 2, 3), (1, 1, 1), (0, 0, 1), (0, 1, 0), (1, 1, 3))
>>> y = cross_tables([conds[0]] * 3, {0: 0, 1: 1, 2: 33}, 2)  # 3 in 2 words: sparse
>>> y.ent, y.ent_start, y.run_start, y.run_word, y.run_mask, y.run_ent, y.run_rank
((0, 1, 33, 0, 1, 33), (0, 3, 6), (0, 0, 0), (0,), (0,), (0,), (0,))
>>> z = cross_tables([conds[0]] * 4, {0: 0, 1: 1, 2: 33, 3: 34}, 2)  # 4 in 2: dense
>>> z.ent_start, z.run_start, z.run_word, z.run_mask, z.run_ent, z.run_rank
((0, 0, 0), (0, 2, 4), (0, 1, 0, 1), (3, 6, 3, 6), (0, 2, 4, 6, 8), (0, 1, 33, 34, 0, 1, 33, 34))
>>> z.run_split, z.chunk_at, [hex(x) for x in z.chunk_lanes]  # two counts a chunk: by chunks
((2, 4), (0, 32, 0, 32), ['0x101', '0x10100', '0x101', '0x10100'])
>>> y = cross_tables([conds[0]] * 4, {0: 0, 1: 9, 2: 33, 3: 34}, 2)  # ranks 0 and 9: two chunks
>>> y.run_word, y.run_split, y.run_chunk, y.chunk_at  # word 1 by chunks first, word 0 by ranks
((1, 0, 1, 0), (1, 3), (0, 1, 1, 2, 2), (32, 32))
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from pnl.firing import capacities, rule
from pnl.ir import Net, Transition


@dataclass(frozen=True, slots=True, order=True)
class Cond:
    """One condition: the quantity of ``place`` (``total``: ``m + pending``, else ``m``)
    is ``< k`` (``below``) or ``>= k``; it flips when the quantity crosses ``k``."""

    place: int
    total: bool
    k: int
    below: bool

    @property
    def seg(self) -> int:
        """The segment of its quantity: ``2 * place`` (marking) or ``2 * place + 1`` (total)."""
        return 2 * self.place + int(self.total)


def transition_conditions(net: Net, t: Transition, token_max: int) -> tuple[Cond, ...] | None:
    """The conditions of ``t`` that can change, sorted; ``None``: ``t`` is never enabled.
    Read from the firing rule of :func:`pnl.firing.rule`."""
    r = rule(t, capacities(net))
    out: list[Cond] = []
    for p, w in r.need:
        if w > token_max:
            return None
        if w > 0:
            out.append(Cond(p, False, w, False))
    for p, w in r.inhibit:
        if w <= 0:
            return None
        if w <= token_max:
            out.append(Cond(p, False, w, True))
    for p, room in r.room:  # the largest m + pending that lets t start
        if room < 0:
            return None
        if room < 2 * token_max:
            out.append(Cond(p, True, room + 1, True))
    return tuple(sorted(set(out)))


def conditions(net: Net, token_max: int) -> tuple[tuple[Cond, ...] | None, ...]:
    """:func:`transition_conditions` of every transition, by index."""
    return tuple(transition_conditions(net, t, token_max) for t in net.transitions)


# A group is walked by runs when it has at least this many transitions a bitmap word on
# average; a group spread thinly over the words (TokenRing-PT-010: 20 transitions in 16
# words) costs less one transition at a time.
DENSE_PER_RUN = 2
# A run moves its counts by chunks of eight (one 64-bit add) when it has at least this many
# counted transitions a chunk, else one count at a time (bench/bench_c.py: a chunk costs
# about as much as two counts one at a time).
LANE_MIN = 2


@dataclass(frozen=True, slots=True)
class CrossTables:
    """The conditions as the C table walk reads them (each list padded to one entry).

    Segment ``s``'s groups are ``grp_start[s] .. grp_start[s+1]-1``, by threshold
    ``grp_k``.  A group's transitions are listed in one of two ways:

    * *sparse* (one at a time): ranks ``ent[ent_start[g] .. ent_start[g+1]-1]``, the
      counted ones before ``ent_direct[g]``;
    * *dense* (by bitmap word): its *runs* ``run_start[g] .. run_start[g+1]-1``, run
      ``j`` being word ``run_word[j]`` with ``run_mask[j]`` the bits of all the group's
      transitions there, ``run_direct[j]`` those with this one condition, and the ranks
      of the counted ones ``run_rank[run_ent[j] .. run_ent[j+1]-1]``, and again as
      *chunks* ``run_chunk[j] .. run_chunk[j+1]-1`` of eight counts: chunk ``c`` covers
      ``unmet[chunk_at[c] .. chunk_at[c]+7]`` (``chunk_at`` a multiple of 8) and
      ``chunk_lanes[c]`` has 1 in the byte of each counted one there (byte ``i`` is bits
      ``8i .. 8i+7``), so the counts of a chunk move with one 64-bit add or subtract;
      the group's runs ``run_start[g] .. run_split[g]-1`` are walked by their chunks,
      the rest by ranks (a run by ranks has no chunks);
      ``grp_ndirect[g]`` counts its one-condition transitions (0 for a sparse group).

    ``unmet0[rank]`` is 1 for a transition that is never enabled, else 0 (the counts
    start from it).
    """

    grp_start: tuple[int, ...]
    grp_k: tuple[int, ...]
    grp_below: tuple[int, ...]
    ent_start: tuple[int, ...]
    ent_direct: tuple[int, ...]
    ent: tuple[int, ...]
    grp_ndirect: tuple[int, ...]
    run_start: tuple[int, ...]
    run_word: tuple[int, ...]
    run_mask: tuple[int, ...]
    run_direct: tuple[int, ...]
    run_ent: tuple[int, ...]
    run_rank: tuple[int, ...]
    run_split: tuple[int, ...]
    run_chunk: tuple[int, ...]
    chunk_at: tuple[int, ...]
    chunk_lanes: tuple[int, ...]
    unmet0: tuple[int, ...]
    max_conditions: int  # of one transition: the counts stay below or at this

    @property
    def n_groups(self) -> int:
        return len(self.ent_start) - 1

    @property
    def n_runs(self) -> int:
        return len(self.run_ent) - 1


def cross_tables(
    conds: Sequence[tuple[Cond, ...] | None], rank: Mapping[int, int], n_places: int
) -> CrossTables:
    """The tables of ``conds`` (by transition index) with transitions named by ``rank``."""
    groups = _groups(conds, rank)
    by_seg: dict[int, list[tuple[int, int, bool]]] = {}
    for key in sorted(groups):
        by_seg.setdefault(key[0], []).append(key)
    layout = _Layout()
    for seg in range(2 * n_places):
        for key in by_seg.get(seg, ()):
            _, k, below = key
            layout.group(k, below, *groups[key])
        layout.grp_start.append(len(layout.grp_k))
    unmet0 = [0] * len(conds)
    for ti, cs in enumerate(conds):
        if cs is None:
            unmet0[rank[ti]] = 1
    return layout.tables(unmet0, max((len(cs) for cs in conds if cs), default=1))


def _groups(
    conds: Sequence[tuple[Cond, ...] | None], rank: Mapping[int, int]
) -> dict[tuple[int, int, bool], tuple[list[int], list[int]]]:
    """The groups of conditions, keyed by (segment, threshold, below): the ranks of the
    transitions of two or more conditions (counted) and of one (direct), in index order."""
    groups: dict[tuple[int, int, bool], tuple[list[int], list[int]]] = {}
    for ti, cs in enumerate(conds):
        if not cs:
            continue
        for c in cs:
            counted, direct = groups.setdefault((c.seg, c.k, c.below), ([], []))
            (direct if len(cs) == 1 else counted).append(rank[ti])
    return groups


def _pad(xs: list[int]) -> tuple[int, ...]:
    return tuple(xs) or (0,)


def _bits(ranks: Sequence[int], word: int) -> int:
    """The mask of the ``ranks`` that lie in bitmap word ``word``."""
    return sum(1 << (r & 31) for r in ranks if r >> 5 == word)


@dataclass(slots=True)
class _Layout:
    """The lists of :class:`CrossTables` as they are filled, one group after the other
    (segment by segment; the caller closes each segment in ``grp_start``)."""

    grp_start: list[int] = field(default_factory=lambda: [0])
    grp_k: list[int] = field(default_factory=list)
    grp_below: list[int] = field(default_factory=list)
    ent_start: list[int] = field(default_factory=lambda: [0])
    ent_direct: list[int] = field(default_factory=list)
    ent: list[int] = field(default_factory=list)
    grp_ndirect: list[int] = field(default_factory=list)
    run_start: list[int] = field(default_factory=lambda: [0])
    run_word: list[int] = field(default_factory=list)
    run_mask: list[int] = field(default_factory=list)
    run_direct: list[int] = field(default_factory=list)
    run_ent: list[int] = field(default_factory=lambda: [0])
    run_rank: list[int] = field(default_factory=list)
    run_split: list[int] = field(default_factory=list)
    run_chunk: list[int] = field(default_factory=lambda: [0])
    chunk_at: list[int] = field(default_factory=list)
    chunk_lanes: list[int] = field(default_factory=list)

    def group(self, k: int, below: bool, counted: list[int], direct: list[int]) -> None:
        """Add the group of threshold ``k`` with these ranks: dense (by runs) when it has
        at least :data:`DENSE_PER_RUN` transitions a bitmap word it touches, else sparse."""
        self.grp_k.append(k)
        self.grp_below.append(int(below))
        words = sorted({r >> 5 for r in counted + direct})
        if len(counted) + len(direct) >= DENSE_PER_RUN * len(words):
            self._dense(counted, direct, words)
            self.ent_direct.append(len(self.ent))  # no sparse entries
        else:
            self._sparse(counted, direct)
        self.ent_start.append(len(self.ent))
        self.run_start.append(len(self.run_word))

    def _sparse(self, counted: list[int], direct: list[int]) -> None:
        self.grp_ndirect.append(0)
        self.run_split.append(len(self.run_word))
        self.ent.extend(sorted(counted))
        self.ent_direct.append(len(self.ent))
        self.ent.extend(sorted(direct))

    def _dense(self, counted: list[int], direct: list[int], words: list[int]) -> None:
        """One run a word; the runs of at least :data:`LANE_MIN` counted transitions a
        chunk they touch come first, with their chunks."""
        self.grp_ndirect.append(len(direct))
        mine = {w: sorted(r for r in counted if r >> 5 == w) for w in words}
        chunks = {w: sorted({r & ~7 for r in mine[w]}) for w in words}
        lane = [w for w in words if mine[w] and len(mine[w]) >= LANE_MIN * len(chunks[w])]
        self.run_split.append(len(self.run_word) + len(lane))
        for w in lane + [w for w in words if w not in lane]:
            self.run_word.append(w)
            self.run_mask.append(_bits(counted + direct, w))
            self.run_direct.append(_bits(direct, w))
            self.run_rank.extend(mine[w])
            self.run_ent.append(len(self.run_rank))
            for at in chunks[w] if w in lane else ():
                self.chunk_at.append(at)
                self.chunk_lanes.append(sum(1 << 8 * (r & 7) for r in mine[w] if r & ~7 == at))
            self.run_chunk.append(len(self.chunk_at))

    def tables(self, unmet0: list[int], max_conditions: int) -> CrossTables:
        """The finished tables (the lists of entries padded to one)."""
        return CrossTables(
            tuple(self.grp_start),
            _pad(self.grp_k),
            _pad(self.grp_below),
            tuple(self.ent_start),
            _pad(self.ent_direct),
            _pad(self.ent),
            _pad(self.grp_ndirect),
            tuple(self.run_start),
            _pad(self.run_word),
            _pad(self.run_mask),
            _pad(self.run_direct),
            tuple(self.run_ent),
            _pad(self.run_rank),
            _pad(self.run_split),
            tuple(self.run_chunk),
            _pad(self.chunk_at),
            _pad(self.chunk_lanes),
            _pad(unmet0),
            max_conditions,
        )
