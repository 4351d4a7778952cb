"""The C API of the generated code: statuses for every misuse, hooks, reentrancy, time
wrap-around, several instances, step_limit, queries.  A hand-written C program (as a
user would write) drives a small generated net and checks every answer."""

from __future__ import annotations

import subprocess

from test_c_harness import build, need

from pnl.build import NetBuilder
from pnl.compiler.c.cgen import generate_c
from pnl.ir import HostCall, HostRole, Net, Timing, TimingKind


def api_net() -> Net:
    b = NetBuilder("Api")
    b.place("IN", host=HostRole.INPUT, capacity=3)
    b.place("OUT", host=HostRole.OUTPUT)
    b.place("BUF")
    b.place("BIG", host=HostRole.INPUT)
    b.place("L", host=HostRole.INPUT)
    b.transition(
        "MOVE",
        pre={"IN": 1},
        post={"BUF": 1},
        timing=Timing(TimingKind.FIXED, delay=5),
        action=HostCall("act", (1,)),
    )
    b.transition("EMIT", pre={"BUF": 1}, post={"OUT": 1}, guard=HostCall("ok", (0,)))
    b.transition("LOOP", pre={"L": 1}, post={"L": 1})
    return b.build()


MAIN = r"""
#include <stdio.h>
#include <string.h>
#include "api.h"

#define CHECK(c) \
    do { if (!(c)) { printf("FAIL line %d: %s\n", __LINE__, #c); return 1; } } while (0)

typedef struct host { api_t *net; int step_rc; int inject_in_guard_rc; int acts; int instants;
                      int bad_on_instant; } host_t;

static void act(void *user, int32_t a0)
{
    host_t *h = (host_t *)user;
    h->acts += (int)a0;
    h->step_rc = (int)api_step(h->net, 0U);          /* not allowed: reentrant */
}

static bool ok(void *user, int32_t a0)
{
    host_t *h = (host_t *)user;
    uint32_t n = 0U;
    h->inject_in_guard_rc = api_inject(h->net, API_PLACE_BIG, 1U); /* guards must be pure */
    (void)api_tokens(h->net, API_PLACE_BUF, &n);       /* queries are fine */
    return a0 == 0 && n > 0U;
}

static void on_instant(void *user, api_tick_t now)
{
    host_t *h = (host_t *)user;
    (void)now;
    h->instants++;
    if (h->bad_on_instant) {
        h->step_rc = (int)api_step(h->net, now);
    }
}

int main(void)
{
    api_t a, b;
    host_t ha, hb;
    api_hooks_t hooks_a, hooks_b, broken;
    api_tick_t dl = 0U;
    uint32_t n = 0U;
    memset(&ha, 0, sizeof ha); memset(&hb, 0, sizeof hb);
    ha.net = &a; hb.net = &b;
    hooks_a.user = &ha; hooks_a.act = act; hooks_a.ok = ok; hooks_a.on_instant = on_instant;
    hooks_a.trace = NULL;
    hooks_b = hooks_a; hooks_b.user = &hb;
    broken = hooks_a; broken.ok = NULL;

    CHECK(api_init(&a, NULL, 1U, API_POLICY_ORDER) == API_E_ARG);       /* hooks needed */
    CHECK(api_init(&a, &broken, 1U, API_POLICY_ORDER) == API_E_ARG);    /* a NULL hook */
    CHECK(api_init(&a, &hooks_a, 1U, (api_policy_t)7) == API_E_ARG);
    CHECK(api_init(NULL, &hooks_a, 1U, API_POLICY_ORDER) == API_E_ARG);
    CHECK(api_init(&a, &hooks_a, 1U, API_POLICY_ORDER) == API_OK);
    CHECK(api_init(&b, &hooks_b, 2U, API_POLICY_RANDOM) == API_OK);
    CHECK(api_now(&a) == 0U);

    /* host places */
    CHECK(api_inject(&a, API_PLACE_OUT, 1U) == API_E_NOT_INPUT);
    CHECK(api_inject(&a, API_PLACE_BUF, 1U) == API_E_NOT_INPUT);
    CHECK(api_take(&a, API_PLACE_IN, 1U, &n) == API_E_NOT_OUTPUT);
    CHECK(api_inject(&a, API_PLACE_IN, 0U) == API_E_RANGE);
    CHECK(api_inject(&a, (api_place_t)99, 1U) == API_E_RANGE);
    CHECK(api_tokens(&a, (api_place_t)99, &n) == API_E_RANGE);
    CHECK(api_enabled(&a, (api_transition_t)99) == API_E_RANGE);
    CHECK(api_inject(&a, API_PLACE_IN, 4U) == API_E_CAPACITY);
    CHECK(api_inject(&a, API_PLACE_IN, 2U) == API_OK);
    CHECK(api_enabled(&a, API_TRANS_MOVE) == 1);
    CHECK(api_enabled(&a, API_TRANS_EMIT) == 0);
    CHECK(api_next_deadline(&a, &dl) == 0);

    /* two starts at time 0; the action's call of step is refused */
    CHECK(api_step(&a, 0U) == 2);
    CHECK(ha.acts == 2 && ha.step_rc == API_E_REENTRANT);
    CHECK(api_tokens(&a, API_PLACE_IN, &n) == API_OK && n == 0U);
    CHECK(api_next_deadline(&a, &dl) == 1 && dl == 5U);
    CHECK(api_step(&a, 3U) == 0);
    CHECK(api_step(&a, 2U) == API_E_TIME);
    CHECK(api_now(&a) == 3U);

    /* at 5 both moves end and EMIT fires twice (the guard's inject is refused) */
    CHECK(api_step(&a, 5U) == 2);
    CHECK(ha.inject_in_guard_rc == API_E_REENTRANT);
    CHECK(api_tokens(&a, API_PLACE_OUT, &n) == API_OK && n == 2U);
    CHECK(api_take(&a, API_PLACE_OUT, 5U, &n) == API_OK && n == 2U);
    CHECK(api_take(&a, API_PLACE_OUT, 5U, &n) == API_OK && n == 0U);
    CHECK(api_firings(&a) == 4U);

    /* the other instance is untouched */
    CHECK(api_now(&b) == 0U && api_firings(&b) == 0U);

    /* step_limit: one firing per call, the instant goes on in the next call */
    CHECK(api_inject(&a, API_PLACE_IN, 2U) == API_OK);
    CHECK(api_step_limit(&a, 5U, 1U) == 1);
    CHECK(api_step_limit(&a, 5U, 1U) == 1);
    CHECK(api_step_limit(&a, 5U, 1U) == 0);

    /* more than MAX_INFLIGHT (2) timed firings at once is a sticky fault */
    CHECK(api_inject(&a, API_PLACE_IN, 1U) == API_OK);
    CHECK(api_step(&a, 6U) == API_E_INFLIGHT_FULL);
    CHECK(api_step(&a, 7U) == API_E_INFLIGHT_FULL);
    CHECK(api_inject(&a, API_PLACE_IN, 1U) == API_E_INFLIGHT_FULL);
    CHECK(api_init(&a, &hooks_a, 1U, API_POLICY_ORDER) == API_OK);

    /* token overflow of an unbounded place (16-bit default) */
    CHECK(api_inject(&a, API_PLACE_BIG, 65535U) == API_OK);
    CHECK(api_inject(&a, API_PLACE_BIG, 1U) == API_E_OVERFLOW);

    /* zeno: an immediate self-loop is stopped at MAX_FIRINGS_PER_INSTANT */
    CHECK(api_inject(&a, API_PLACE_L, 1U) == API_OK);
    CHECK(api_step(&a, 1U) == API_E_ZENO);
    CHECK(api_step(&a, 2U) == API_E_ZENO);
    CHECK(api_firings(&a) == 1000U);
    CHECK(strcmp(api_status_text(API_E_ZENO), "too many firings in one instant (zeno)") == 0);
    CHECK(api_init(&a, &hooks_a, 1U, API_POLICY_ORDER) == API_OK);

    /* on_instant may not call step either */
    ha.bad_on_instant = 1;
    CHECK(api_step(&a, 0U) == 0 && ha.step_rc == API_E_REENTRANT);
    ha.bad_on_instant = 0;

    /* time wraps around: a firing started at 2^32 - 2 with delay 5 ends at 3 */
    CHECK(api_step(&a, 0x7FFFFFFFU) == 0);
    CHECK(api_step(&a, 0xFFFFFFFEU) == 0);
    CHECK(api_inject(&a, API_PLACE_IN, 1U) == API_OK);
    CHECK(api_step(&a, 0xFFFFFFFEU) == 1);
    CHECK(api_next_deadline(&a, &dl) == 1 && dl == 3U);
    CHECK(api_step(&a, 2U) == 0);
    CHECK(api_tokens(&a, API_PLACE_BUF, &n) == API_OK && n == 0U);
    CHECK(api_step(&a, 3U) == 1);
    CHECK(api_tokens(&a, API_PLACE_OUT, &n) == API_OK && n == 1U);
    CHECK(api_now(&a) == 3U);

    /* advance: the instants before `now`, then the host's inject happens at `now` */
    CHECK(api_advance(&a, 10U) == 0 && api_now(&a) == 10U);
    CHECK(api_inject(&a, API_PLACE_IN, 1U) == API_OK);
    CHECK(api_step(&a, 10U) == 1);
    CHECK(api_next_deadline(&a, &dl) == 1 && dl == 15U);
    CHECK(api_advance(&a, 15U) == 0);            /* the firing due at 15 is left to step */
    CHECK(api_tokens(&a, API_PLACE_BUF, &n) == API_OK && n == 0U);
    CHECK(api_step(&a, 15U) == 1);               /* ends MOVE, then EMIT fires */
    CHECK(api_tokens(&a, API_PLACE_OUT, &n) == API_OK && n == 2U);
    CHECK(api_advance(&a, 14U) == API_E_TIME);

    /* names */
    CHECK(strcmp(api_place_name(API_PLACE_IN), "IN") == 0);
    CHECK(strcmp(api_transition_name(API_TRANS_EMIT), "EMIT") == 0);
    CHECK(api_transition_name((api_transition_t)99) == NULL);
    CHECK(api_tokens(NULL, API_PLACE_IN, &n) == API_E_ARG);
    puts("ok");
    return 0;
}
"""


def test_c_api_statuses_and_hooks() -> None:
    need("gcc")
    files = generate_c(api_net(), prefix="api")
    flags = (
        "-O0",
        "-g",
        "-fsanitize=address,undefined",
        "-fno-sanitize-recover=all",
        "-DAPI_MAX_INFLIGHT=2",
        "-DAPI_MAX_FIRINGS_PER_INSTANT=1000UL",
    )
    exe = build(files, MAIN, flags=flags)
    res = subprocess.run([str(exe)], capture_output=True, text=True, timeout=60)
    assert res.stdout.strip() == "ok", res.stdout + res.stderr
