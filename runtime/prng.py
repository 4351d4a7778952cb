"""The runtime's pseudo-random generator: xoshiro256** seeded by SplitMix64.

Specified exactly in ``docs/runtime.md`` so that the C back end reproduces
every draw bit for bit.  All arithmetic is on unsigned 64-bit integers
(``& MASK64`` after every operation that may overflow).

* Seeding: an integer ``seed`` with ``0 <= seed < 2**64``; the four state
  words are four successive outputs of SplitMix64 started at ``x = seed``.
* :meth:`Prng.next_u64` is xoshiro256** (Blackman & Vigna, 2018).
* :meth:`Prng.next_double` is ``(next_u64() >> 11) * 2**-53``, in ``[0, 1)``.
* :meth:`Prng.below` is ``next_u64() % n`` (one draw, modulo bias accepted).
* :meth:`Prng.exponential_ticks` is ``floor(-mean * log(1.0 - u))`` with
  ``u = next_double()`` and C's ``log`` (CPython's ``math.log`` calls libm).

>>> rng = Prng(0)
>>> hex(rng.next_u64())
'0x99ec5f36cb75f2b4'
>>> Prng(42).below(6) == Prng(42).below(6)
True
"""

from __future__ import annotations

import math

MASK64 = (1 << 64) - 1
_GOLDEN = 0x9E3779B97F4A7C15
_MIX1 = 0xBF58476D1CE4E5B9
_MIX2 = 0x94D049BB133111EB
_TWO_M53 = 2.0**-53
_floor, _log = math.floor, math.log


def splitmix64_stream(seed: int, count: int) -> list[int]:
    """The first ``count`` outputs of SplitMix64 started at ``x = seed``.

    >>> [hex(v) for v in splitmix64_stream(0, 2)]
    ['0xe220a8397b1dcdaf', '0x6e789e6aa1b965f4']
    """
    x = seed & MASK64
    out: list[int] = []
    for _ in range(count):
        x = (x + _GOLDEN) & MASK64
        z = x
        z = ((z ^ (z >> 30)) * _MIX1) & MASK64
        z = ((z ^ (z >> 27)) * _MIX2) & MASK64
        out.append(z ^ (z >> 31))
    return out


def _generate(st: list[int], count: int) -> list[int]:
    """``count`` xoshiro256** outputs from the state ``st`` (updated in place)."""
    s0, s1, s2, s3 = st
    out: list[int] = []
    append = out.append
    for _ in range(count):
        x = (s1 * 5) & MASK64
        append((((x << 7) | (x >> 57)) * 9) & MASK64)  # the bits above 64 drop out
        t = (s1 << 17) & MASK64
        s2 ^= s0
        s3 ^= s1
        s1 ^= s2
        s0 ^= s3
        s2 ^= t
        s3 = ((s3 << 45) | (s3 >> 19)) & MASK64
    st[:] = [s0, s1, s2, s3]
    return out


_BLOCK = 128  # outputs generated at a time (a pure speed-up: the sequence is the same)


class Prng:
    """xoshiro256** with SplitMix64 seeding; every method consumes exactly one ``next_u64``.

    Outputs are generated in blocks of 128 into a buffer (Python integer
    arithmetic is cheaper in one tight loop); this changes nothing in the
    sequence.  :attr:`draws` counts the outputs consumed so far.
    """

    __slots__ = ("_state", "_snap", "_buf", "_i", "_base")

    def __init__(self, seed: int = 0) -> None:
        if not isinstance(seed, int) or isinstance(seed, bool):
            raise TypeError(f"seed must be an integer, not {type(seed).__name__}")
        if not 0 <= seed <= MASK64:
            raise ValueError(f"seed {seed} is out of range: it must be in 0 .. 2**64-1")
        self._state = splitmix64_stream(seed, 4)  # the state after the buffered outputs
        self._snap = tuple(self._state)  # the state before the first buffered output
        self._buf: list[int] = []
        self._i = 0
        self._base = 0

    @property
    def draws(self) -> int:
        """How many outputs (``next_u64`` calls) have been consumed."""
        return self._base + self._i

    def state(self) -> tuple[int, int, int, int]:
        """The four state words s[0] .. s[3] after the outputs consumed so far."""
        st = list(self._snap)
        _generate(st, self._i)
        return (st[0], st[1], st[2], st[3])

    def _refill(self) -> None:
        self._base += len(self._buf)
        self._snap = tuple(self._state)
        self._buf = _generate(self._state, _BLOCK)
        self._i = 0

    def next_u64(self) -> int:
        """One xoshiro256** output: ``rotl(s[1] * 5, 7) * 9``, then the state update."""
        i = self._i
        if i == len(self._buf):
            self._refill()
            i = 0
        self._i = i + 1
        return self._buf[i]

    def next_double(self) -> float:
        """A double in ``[0, 1)``: the top 53 bits of one output times ``2**-53``."""
        return (self.next_u64() >> 11) * _TWO_M53

    def below(self, n: int) -> int:
        """An integer in ``[0, n)``: ``next_u64() % n`` (``n >= 1``)."""
        if n < 1:
            raise ValueError(f"below({n}): n must be >= 1")
        i = self._i
        if i == len(self._buf):
            self._refill()
            i = 0
        self._i = i + 1
        return self._buf[i] % n

    def uniform_int(self, low: int, high: int) -> int:
        """An integer in ``[low, high]``: ``low + next_u64() % (high - low + 1)``."""
        if high < low:
            raise ValueError(f"uniform_int({low}, {high}): empty range")
        i = self._i
        if i == len(self._buf):
            self._refill()
            i = 0
        self._i = i + 1
        return low + self._buf[i] % (high - low + 1)

    def exponential_ticks(self, mean: float) -> int:
        """``floor(-mean * log(1.0 - u))`` for one ``u = next_double()``: whole ticks >= 0."""
        i = self._i
        if i == len(self._buf):
            self._refill()
            i = 0
        self._i = i + 1
        value = _floor(-mean * _log(1.0 - (self._buf[i] >> 11) * _TWO_M53))
        return value if value > 0 else 0
