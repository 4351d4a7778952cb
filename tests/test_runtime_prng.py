"""Known-answer vectors of the runtime PRNG (the same table is in docs/runtime.md)."""

from __future__ import annotations

import hashlib

import pytest

from pnl.runtime.prng import MASK64, Prng, splitmix64_stream

VECTORS = {
    0: (
        (0xE220A8397B1DCDAF, 0x6E789E6AA1B965F4, 0x06C45D188009454F, 0xF88BB8A8724C81EC),
        (0x99EC5F36CB75F2B4, 0xBF6E1F784956452A, 0x1A5F849D4933E6E0, 0x6AA594F1262D2D2C),
        (0.60126299941790484, 0.74777409254723981, 0.10301998939503632, 0.4165890778296456),
        (2, 3, 0, 1, 3, 20, 1, 1),
        (2, 4, 2, 2, 3, 4, 2, 5),
    ),
    1: (
        (0x910A2DEC89025CC1, 0xBEEB8DA1658EEC67, 0xF893A2EEFB32555E, 0x71C18690EE42C90B),
        (0xB3F2AF6D0FC710C5, 0x853B559647364CEA, 0x92F89756082A4514, 0x642E1C7BC266A3A7),
        (0.70292183315885048, 0.52043661993885693, 0.5741057000197225, 0.39132860204190445),
        (3, 1, 2, 1, 2, 0, 0, 1),
        (3, 4, 2, 5, 5, 4, 4, 3),
    ),
    42: (
        (0xBDD732262FEB6E95, 0x28EFE333B266F103, 0x47526757130F9F52, 0x581CE1FF0E4AE394),
        (0x15780B2E0C2EC716, 0x6104D9866D113A7E, 0xAE17533239E499A1, 0xECB8AD4703B360A1),
        (0.083862971059882163, 0.37898025066266861, 0.68004341102813937, 0.92469294532538759),
        (0, 1, 2, 6, 12, 3, 3, 4),
        (4, 4, 3, 3, 2, 2, 4, 5),
    ),
}


@pytest.mark.parametrize("seed", sorted(VECTORS))
def test_known_answers(seed: int) -> None:
    state, words, doubles, exps, uniforms = VECTORS[seed]
    assert Prng(seed).state() == state
    rng = Prng(seed)
    assert tuple(rng.next_u64() for _ in range(4)) == words
    assert rng.draws == 4
    rng = Prng(seed)
    assert tuple(rng.next_double() for _ in range(4)) == doubles
    rng = Prng(seed)
    assert tuple(rng.exponential_ticks(2.5) for _ in range(8)) == exps
    rng = Prng(seed)
    assert tuple(rng.uniform_int(2, 5) for _ in range(8)) == uniforms


def test_splitmix_seed_zero() -> None:
    assert splitmix64_stream(0, 1) == [0xE220A8397B1DCDAF]


def test_below_is_modulo_of_one_draw() -> None:
    a, b = Prng(7), Prng(7)
    for n in (1, 2, 3, 10, 1000):
        assert a.below(n) == b.next_u64() % n


def test_largest_seed_accepted_and_bad_seeds_rejected() -> None:
    Prng(MASK64).next_u64()
    with pytest.raises(ValueError, match="out of range"):
        Prng(-1)
    with pytest.raises(ValueError, match="out of range"):
        Prng(1 << 64)
    with pytest.raises(TypeError):
        Prng(1.5)  # type: ignore[arg-type]


def test_doubles_in_unit_interval_and_exponential_mean() -> None:
    rng = Prng(3)
    xs = [rng.next_double() for _ in range(20000)]
    assert all(0.0 <= x < 1.0 for x in xs)
    assert abs(sum(xs) / len(xs) - 0.5) < 0.01
    rng = Prng(4)
    # floor of Exp(mean 10) has mean 1/(e^(1/10) - 1) ~= 9.508
    ys = [rng.exponential_ticks(10.0) for _ in range(20000)]
    assert abs(sum(ys) / len(ys) - 9.508) < 0.3
    assert min(ys) == 0


def test_empty_ranges_rejected() -> None:
    with pytest.raises(ValueError):
        Prng(0).below(0)
    with pytest.raises(ValueError):
        Prng(0).uniform_int(3, 2)


def test_long_stream_across_buffer_blocks() -> None:
    # computed with the reference C code of docs/runtime.md (one decimal output per line)
    rng = Prng(2**64 - 1)
    outs = [rng.next_u64() for _ in range(10000)]
    assert outs[128] == 16135787981150154170  # first output of the second buffered block
    assert outs[-1] == 15683018422313792818
    text = "".join(f"{v}\n" for v in outs).encode()
    assert (
        hashlib.sha256(text).hexdigest()
        == "7b69aba201f5a0ac7ccc89e8491b33952e27df337053a215cc88c32a02a1a00d"
    )
    assert rng.draws == 10000
    st = rng.state()  # the state after 10000 outputs continues the same stream
    again = Prng(2**64 - 1)
    for _ in range(10000):
        again.next_u64()
    assert again.state() == st and again.next_u64() == rng.next_u64()
