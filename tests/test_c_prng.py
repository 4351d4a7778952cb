"""The PRNG in C (``runtime/c/pnl_prng.h``) draws exactly what the Python runtime draws."""

from __future__ import annotations

import subprocess

from test_c_harness import ROOT, build, need

from pnl.runtime.prng import Prng

SEEDS = [0, 1, 42, 2**64 - 1, 123456789012345678]
MEANS = [0.0, 0.5, 2.5, 1e-3, 1000.0]

MAIN = r"""
#include <inttypes.h>
#include <stdio.h>
#include "pnl_prng.h"

static const uint64_t seeds[] = { %(seeds)s };
static const double means[] = { %(means)s };

int main(void)
{
    unsigned i, j, k;
    for (i = 0U; i < sizeof seeds / sizeof seeds[0]; i++) {
        uint64_t s[4];
        pnl_prng_seed(s, seeds[i]);
        printf("state %%016" PRIx64 " %%016" PRIx64 " %%016" PRIx64 " %%016" PRIx64 "\n",
            s[0], s[1], s[2], s[3]);
        for (j = 0U; j < 4U; j++) {
            printf("u64 %%016" PRIx64 "\n", pnl_prng_next_u64(s));
        }
        for (j = 0U; j < 4U; j++) {
            printf("double %%.17g\n", pnl_prng_next_double(s));
        }
        for (k = 0U; k < sizeof means / sizeof means[0]; k++) {
            for (j = 0U; j < 200U; j++) {
                printf("exp %%" PRIu64 "\n",
                    pnl_prng_exponential_ticks(s, means[k], UINT64_C(0xFFFFFFFFFFFFFFFF)));
            }
        }
        for (j = 0U; j < 50U; j++) {
            printf("uni %%" PRIu64 "\n", pnl_prng_uniform(s, 2U, 5U));
        }
        for (j = 0U; j < 50U; j++) {
            printf("below %%" PRIu64 "\n", pnl_prng_next_u64(s) %% 7U);
        }
    }
    return 0;
}
"""


def _python_lines() -> list[str]:
    out = []
    for seed in SEEDS:
        r = Prng(seed)
        out.append("state " + " ".join(f"{w:016x}" for w in r.state()))
        out += [f"u64 {r.next_u64():016x}" for _ in range(4)]
        out += [f"double {r.next_double()!r}" for _ in range(4)]
        for mean in MEANS:
            out += [f"exp {r.exponential_ticks(mean)}" for _ in range(200)]
        out += [f"uni {r.uniform_int(2, 5)}" for _ in range(50)]
        out += [f"below {r.below(7)}" for _ in range(50)]
    return out


def test_c_prng_matches_python() -> None:
    need("gcc")
    support = (ROOT / "runtime" / "c" / "pnl_prng.h").read_text()
    main = MAIN % {
        "seeds": ", ".join(f"UINT64_C({s})" for s in SEEDS),
        "means": ", ".join(repr(m) for m in MEANS),
    }
    for flags in (("-O0",), ("-O2",)):
        exe = build({"pnl_prng.h": support}, main, flags=flags)
        c_lines = subprocess.run([str(exe)], capture_output=True, text=True).stdout.splitlines()
        py = _python_lines()
        assert len(c_lines) == len(py)
        for c, p in zip(c_lines, py, strict=True):
            if c.startswith("double"):
                assert float(c.split()[1]) == float(p.split()[1])
            else:
                assert c == p
