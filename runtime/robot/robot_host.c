/* robot_host.c - the virtual dual-arm robot in C, host of the generated Robot 1, 2 and 3
 * controllers (pnlc compile models/dual_arm/robotN.pnl --target c --prefix robotN).
 *
 * This is what a user writes around generated code: the robot's geometry, the component
 * file and its pointer, and the arithmetic of the guards and actions the nets name.  It
 * mirrors pnl/runtime/robot (host.py, geometry.py, checker.py, run.py) so that the
 * step counts of the paper's Fig. 8 come out exactly as in the Python run.
 *
 *   robot_host run ROBOT FILE [SD [PCBS]]      one run: ROBOT is 1, 2 or 3
 *   robot_host sweep SDMAX FILE...             Fig. 8: Robot 1, Robot 2 and Robot 3 with
 *                                              SD 0..SDMAX for each component file
 * Each run prints one JSON line; sweep prints its wall time on stderr.
 * Build: cc -std=c99 -O2 -I GEN robot_host.c GEN/robot1.c GEN/robot2.c GEN/robot3.c -lm
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "robot1.h"
#include "robot2.h"
#include "robot3.h"

/* ------------------------------------------------------------------ geometry (steps) */

#define STEP_PX 10
#define WIDTH 50
#define HEIGHT 28
#define SHARED_LEFT 4
#define SHARED_RIGHT 46
#define THICKNESS 6
#define FEEDERS 38
#define FEEDER_Y 2
#define PCB_X0 6
#define PCB_X1 44
#define PCB_Y0 8
#define PCB_Y1 26
#define START_Y 14
#define HOME_GAP SHARED_LEFT
#define MAX_COMPONENTS 10000

static int home_x(int arm) { return arm == 1 ? 0 : WIDTH; }
static int max_reach(int arm) { return arm == 1 ? SHARED_RIGHT : SHARED_LEFT; }
static int outward(int arm) { return arm == 1 ? 1 : -1; }
static int boundary_x(int arm) { return arm == 1 ? SHARED_LEFT : SHARED_RIGHT; }
static int iabs(int v) { return v < 0 ? -v : v; }
static int imax(int a, int b) { return a > b ? a : b; }
static int imin(int a, int b) { return a < b ? a : b; }

/* A pixel coordinate rounded to the nearest step (halves round up), as in geometry.py. */
static int px_to_step(double value) { return (int)(value / STEP_PX + 0.5); }

static int in_reach(int arm, int x, int y)
{
    const int lo = imin(home_x(arm), max_reach(arm));
    const int hi = imax(home_x(arm), max_reach(arm));
    return lo <= x && x <= hi && 0 <= y && y <= HEIGHT;
}

/* The pick address of a feeder: centres spread over the shared workspace. */
static void feeder_xy(int feeder, int *x, int *y)
{
    const double span = (double)((SHARED_RIGHT - SHARED_LEFT) * STEP_PX);
    const double centre = SHARED_LEFT * STEP_PX + span * (feeder + 0.5) / FEEDERS;
    *x = px_to_step(centre);
    *y = FEEDER_Y;
}

/* ------------------------------------------------------------------ the robot */

typedef struct component {
    int feeder, x, y; /* x, y: placement position in pixels */
} component_t;

typedef struct arm {
    int x, y, tx, ty, gx, gy;
    int has_job;
    component_t job;
    int steps;
    uint32_t x_step_at; /* the instant at which its latest x step started (UINT32_MAX: none) */
    int x_from;         /* the x at which that step started */
} arm_t;

typedef struct robot {
    const component_t *records;
    int n_records;
    int pointer;   /* the shared file pointer */
    int sd, sd_x;  /* safety distance; sd < 0: no collision manager */
    arm_t arm[3];  /* arm[1], arm[2] */
    int placed, picked, ejected, fed;
    int boards_left; /* boards after the current one: MORE_TO_DO holds one token meanwhile */
    uint32_t last_placement_end;
    int states, collisions, out_of_range;
    int last[5];
    int have_last;
    const char *error; /* the first impossible request (a model error) */
    /* the generated net this robot drives */
    void *net;
    int (*inject_eof)(void *net);
    int (*inject_more)(void *net);
    uint32_t (*now)(const void *net);
    uint32_t (*calling_duration)(const void *net);
} robot_t;

static void fail(robot_t *r, const char *what)
{
    if (r->error == NULL) {
        r->error = what;
    }
}

static void robot_reset(robot_t *r, const component_t *records, int n, int sd)
{
    int a;
    memset(r, 0, sizeof *r);
    r->records = records;
    r->n_records = n;
    r->sd = sd;
    r->sd_x = sd < 0 ? -1 : imin(sd, HOME_GAP);
    for (a = 1; a <= 2; a++) {
        arm_t *m = &r->arm[a];
        m->x = m->tx = m->gx = home_x(a);
        m->y = m->ty = m->gy = START_Y;
        m->x_step_at = UINT32_MAX;
    }
}

static int dx(const robot_t *r) { return r->arm[2].x - r->arm[1].x; }
static int dy(const robot_t *r) { return iabs(r->arm[1].y - r->arm[2].y) - THICKNESS; }

/* DX at both ends of the steps in progress (started at this instant), the smaller: the
 * test before arm 2's turn sees arm 1 during its step (host.py, swept_dx). */
static int swept_dx(const robot_t *r)
{
    const uint32_t now = r->now(r->net);
    const arm_t *a1 = &r->arm[1], *a2 = &r->arm[2];
    const int x1 = a1->x_step_at == now ? imax(a1->x, a1->x_from) : a1->x;
    const int x2 = a2->x_step_at == now ? imin(a2->x, a2->x_from) : a2->x;
    return x2 - x1;
}

/* The independent collision checker: arm bodies as rectangles, in half steps. */
static void record(robot_t *r)
{
    const arm_t *a1 = &r->arm[1], *a2 = &r->arm[2];
    const int state[5] = { a1->x, a1->y, a2->x, a2->y, r->placed };
    int x_overlap, y_overlap;
    if (r->have_last && memcmp(state, r->last, sizeof state) == 0) {
        return;
    }
    memcpy(r->last, state, sizeof state);
    r->have_last = 1;
    r->states++;
    if (!(in_reach(1, a1->x, a1->y) && in_reach(2, a2->x, a2->y))) {
        r->out_of_range++;
    }
    /* arm 1 spans x in (-1, x1), arm 2 spans (x2, WIDTH + 1); both y +- THICKNESS / 2 */
    x_overlap = imin(2 * a1->x, 2 * (WIDTH + 1)) > imax(-2, 2 * a2->x);
    y_overlap = imin(2 * a1->y + THICKNESS, 2 * a2->y + THICKNESS)
        > imax(2 * a1->y - THICKNESS, 2 * a2->y - THICKNESS);
    if (x_overlap && y_overlap) {
        r->collisions++;
    }
}

/* ------------------------------------------------------------------ guards */

static bool g_x_at_target(void *u, int32_t arm)
{
    const arm_t *a = &((robot_t *)u)->arm[arm];
    return a->x == a->tx;
}

static bool g_x_outward(void *u, int32_t arm)
{
    const arm_t *a = &((robot_t *)u)->arm[arm];
    return (a->tx - a->x) * outward((int)arm) > 0;
}

static bool g_x_homeward(void *u, int32_t arm)
{
    const arm_t *a = &((robot_t *)u)->arm[arm];
    return (a->tx - a->x) * outward((int)arm) < 0;
}

static bool g_not_at_home(void *u, int32_t arm)
{
    return ((robot_t *)u)->arm[arm].x != home_x((int)arm);
}

static bool g_y_at_target(void *u, int32_t arm)
{
    const arm_t *a = &((robot_t *)u)->arm[arm];
    return a->y == a->ty;
}

static bool g_y_off_target(void *u, int32_t arm)
{
    const arm_t *a = &((robot_t *)u)->arm[arm];
    return a->y != a->ty;
}

static bool g_no_collision(void *u)
{
    const robot_t *r = (const robot_t *)u;
    return dx(r) > r->sd_x || dy(r) > r->sd;
}

static bool g_x_collision(void *u)
{
    const robot_t *r = (const robot_t *)u;
    return swept_dx(r) >= r->sd_x;
}

static bool g_x_deadlock(void *u)
{
    return g_y_at_target(u, 1) && g_y_at_target(u, 2) && g_x_outward(u, 1) && g_x_outward(u, 2);
}

static int distance(const robot_t *r, int arm)
{
    const arm_t *a = &r->arm[arm];
    return imax(iabs(a->tx - a->x), iabs(a->ty - a->y));
}

static bool g_closer(void *u, int32_t arm)
{
    const robot_t *r = (const robot_t *)u;
    return distance(r, (int)arm) < distance(r, 3 - (int)arm);
}

static bool g_y_approaching(void *u, int32_t arm)
{
    const robot_t *r = (const robot_t *)u;
    const arm_t *a = &r->arm[arm], *b = &r->arm[3 - arm];
    int ny;
    if (a->y == a->ty) {
        return false;
    }
    ny = a->y + (a->ty > a->y ? 1 : -1);
    return iabs(ny - b->y) < iabs(a->y - b->y);
}

/* ------------------------------------------------------------------ actions */

static void a_begin_move(void *u, int32_t arm)
{
    arm_t *a = &((robot_t *)u)->arm[arm];
    a->tx = a->gx;
    a->ty = a->gy;
}

static void a_step_x(void *u, int32_t arm, int32_t direction)
{
    robot_t *r = (robot_t *)u;
    arm_t *a = &r->arm[arm];
    const int nx = a->x + (int)direction * outward((int)arm);
    if ((direction != 1 && direction != -1) || !in_reach((int)arm, nx, a->y)) {
        fail(r, "step_x: the arm cannot step there");
        return;
    }
    a->x_step_at = r->now(r->net); /* the step in progress during this time unit */
    a->x_from = a->x;
    a->x = nx;
    a->steps++;
}

static void a_step_y(void *u, int32_t arm)
{
    robot_t *r = (robot_t *)u;
    arm_t *a = &r->arm[arm];
    if (a->y == a->ty) {
        fail(r, "step_y: the arm is already at its target y");
        return;
    }
    a->y += a->ty > a->y ? 1 : -1;
    a->steps++;
}

static void a_read_record(void *u, int32_t arm)
{
    robot_t *r = (robot_t *)u;
    arm_t *a = &r->arm[arm];
    if (r->pointer >= r->n_records) {
        fail(r, "read_record: reading past the end of the component file");
        return;
    }
    a->job = r->records[r->pointer++];
    a->has_job = 1;
    feeder_xy(a->job.feeder, &a->gx, &a->gy);
    if (r->pointer >= r->n_records && r->inject_eof(r->net) != 0) {
        fail(r, "read_record: cannot put the END_OF_FILE token");
    }
}

static void a_pick(void *u, int32_t arm)
{
    robot_t *r = (robot_t *)u;
    arm_t *a = &r->arm[arm];
    int fx, fy;
    if (!a->has_job) {
        fail(r, "pick: no job");
        return;
    }
    feeder_xy(a->job.feeder, &fx, &fy);
    if (a->x != fx || a->y != fy) {
        fail(r, "pick: away from the feeder");
        return;
    }
    a->gx = px_to_step(a->job.x);
    a->gy = px_to_step(a->job.y);
    r->picked++;
}

static void a_place(void *u, int32_t arm)
{
    robot_t *r = (robot_t *)u;
    arm_t *a = &r->arm[arm];
    uint32_t end;
    if (!a->has_job || a->x != px_to_step(a->job.x) || a->y != px_to_step(a->job.y)) {
        fail(r, "place: away from the placement position");
        return;
    }
    a->has_job = 0;
    r->placed++;
    end = r->now(r->net) + r->calling_duration(r->net);
    if (end > r->last_placement_end) {
        r->last_placement_end = end;
    }
}

static void a_go_home(void *u, int32_t arm)
{
    arm_t *a = &((robot_t *)u)->arm[arm];
    a->gx = home_x((int)arm);
    a->gy = a->y;
}

static void a_leave_shared(void *u, int32_t arm)
{
    arm_t *a = &((robot_t *)u)->arm[arm];
    const int b = boundary_x((int)arm);
    a->gx = (a->x - b) * outward((int)arm) > 0 ? b : a->x;
    a->gy = a->y;
}

static void a_eject_pcb(void *u) { ((robot_t *)u)->ejected++; }
static void a_feed_pcb(void *u)
{
    robot_t *r = (robot_t *)u;
    r->fed++;
    r->boards_left--;
    if (r->boards_left > 0 && r->inject_more(r->net) != 0) { /* one token at a time */
        fail(r, "feed_pcb: cannot put the MORE_TO_DO token");
    }
}
static void a_reset_file_pointer(void *u) { ((robot_t *)u)->pointer = 0; }

static void on_instant(void *u, uint32_t now)
{
    (void)now;
    record((robot_t *)u);
}

/* ------------------------------------------------------------------ one run per robot */

typedef struct result {
    uint32_t steps, end_time, firings;
    int completed, status;
    const char *reason;
} result_t;

/* The same loop as Simulator.run(until=limit): instants at the deadlines, in order. */
#define RUN_NET(P, UP, NETVAR)                                                                \
    do {                                                                                      \
        P##_tick_t dl;                                                                        \
        int32_t rc;                                                                           \
        uint32_t done = 0U;                                                                   \
        res.reason = "quiescent";                                                             \
        res.status = P##_init(&NETVAR, &hooks, 0U, UP##_POLICY_ORDER);                        \
        if (res.status == 0 && r->n_records == 0) {                                           \
            res.status = P##_inject(&NETVAR, UP##_PLACE_END_OF_FILE, 1U);                     \
        }                                                                                     \
        r->boards_left = pcbs - 1;                                                            \
        if (res.status == 0 && r->boards_left > 0) {                                          \
            res.status = P##_inject(&NETVAR, UP##_PLACE_MORE_TO_DO, 1U);                      \
        }                                                                                     \
        rc = res.status == 0 ? P##_step(&NETVAR, 0U) : res.status;                            \
        while (rc >= 0 && r->error == NULL) {                                                 \
            if (P##_next_deadline(&NETVAR, &dl) != 1) {                                       \
                break;                                                                        \
            }                                                                                 \
            if (dl > limit) {                                                                 \
                res.reason = "until";                                                         \
                break;                                                                        \
            }                                                                                 \
            rc = P##_step(&NETVAR, dl);                                                       \
        }                                                                                     \
        if (rc < 0) {                                                                         \
            res.status = rc;                                                                  \
        }                                                                                     \
        res.end_time = strcmp(res.reason, "until") == 0 ? limit : P##_now(&NETVAR);           \
        res.firings = P##_firings(&NETVAR);                                                   \
        (void)P##_tokens(&NETVAR, UP##_PLACE_ALL_DONE, &done);                                \
        res.completed = done >= 1U && r->placed == r->n_records * pcbs && r->error == NULL    \
            && res.status == 0;                                                               \
        res.steps = res.completed ? r->last_placement_end : res.end_time;                     \
    } while (0)

static robot1_t net1;
static robot2_t net2;
static robot3_t net3;

static int inject_eof1(void *n) { return robot1_inject((robot1_t *)n, ROBOT1_PLACE_END_OF_FILE, 1U); }
static int inject_more1(void *n) { return robot1_inject((robot1_t *)n, ROBOT1_PLACE_MORE_TO_DO, 1U); }
static int inject_eof2(void *n) { return robot2_inject((robot2_t *)n, ROBOT2_PLACE_END_OF_FILE, 1U); }
static int inject_more2(void *n) { return robot2_inject((robot2_t *)n, ROBOT2_PLACE_MORE_TO_DO, 1U); }
static int inject_eof3(void *n) { return robot3_inject((robot3_t *)n, ROBOT3_PLACE_END_OF_FILE, 1U); }
static int inject_more3(void *n) { return robot3_inject((robot3_t *)n, ROBOT3_PLACE_MORE_TO_DO, 1U); }
static uint32_t now1(const void *n) { return robot1_now((const robot1_t *)n); }
static uint32_t now2(const void *n) { return robot2_now((const robot2_t *)n); }
static uint32_t now3(const void *n) { return robot3_now((const robot3_t *)n); }
static uint32_t dur1(const void *n) { return robot1_min_duration(robot1_calling((const robot1_t *)n)); }
static uint32_t dur2(const void *n) { return robot2_min_duration(robot2_calling((const robot2_t *)n)); }
static uint32_t dur3(const void *n) { return robot3_min_duration(robot3_calling((const robot3_t *)n)); }

static result_t run_robot1(robot_t *r, int pcbs, uint32_t limit)
{
    const robot1_hooks_t hooks = {
        .user = r, .begin_move = a_begin_move, .eject_pcb = a_eject_pcb, .feed_pcb = a_feed_pcb,
        .go_home = a_go_home, .not_at_home = g_not_at_home, .pick_component = a_pick, .place_component = a_place,
        .read_record = a_read_record, .reset_file_pointer = a_reset_file_pointer,
        .step_x = a_step_x, .step_y = a_step_y, .x_at_target = g_x_at_target,
        .x_homeward = g_x_homeward, .x_outward = g_x_outward, .y_at_target = g_y_at_target,
        .y_off_target = g_y_off_target, .on_instant = on_instant, .trace = NULL,
    };
    result_t res;
    r->net = &net1;
    r->inject_eof = inject_eof1;
    r->inject_more = inject_more1;
    r->now = now1;
    r->calling_duration = dur1;
    RUN_NET(robot1, ROBOT1, net1);
    return res;
}

static result_t run_robot2(robot_t *r, int pcbs, uint32_t limit)
{
    const robot2_hooks_t hooks = {
        .user = r, .begin_move = a_begin_move, .eject_pcb = a_eject_pcb, .feed_pcb = a_feed_pcb,
        .go_home = a_go_home, .leave_shared = a_leave_shared, .not_at_home = g_not_at_home,
        .pick_component = a_pick, .place_component = a_place, .read_record = a_read_record,
        .reset_file_pointer = a_reset_file_pointer, .step_x = a_step_x, .step_y = a_step_y,
        .x_at_target = g_x_at_target, .x_homeward = g_x_homeward, .x_outward = g_x_outward,
        .y_at_target = g_y_at_target, .y_off_target = g_y_off_target, .on_instant = on_instant,
        .trace = NULL,
    };
    result_t res;
    r->net = &net2;
    r->inject_eof = inject_eof2;
    r->inject_more = inject_more2;
    r->now = now2;
    r->calling_duration = dur2;
    RUN_NET(robot2, ROBOT2, net2);
    return res;
}

static result_t run_robot3(robot_t *r, int pcbs, uint32_t limit)
{
    const robot3_hooks_t hooks = {
        .user = r, .begin_move = a_begin_move, .closer = g_closer, .eject_pcb = a_eject_pcb,
        .feed_pcb = a_feed_pcb, .go_home = a_go_home, .no_collision = g_no_collision,
        .not_at_home = g_not_at_home, .pick_component = a_pick, .place_component = a_place,
        .read_record = a_read_record, .reset_file_pointer = a_reset_file_pointer,
        .step_x = a_step_x, .step_y = a_step_y, .x_at_target = g_x_at_target,
        .x_collision = g_x_collision, .x_deadlock = g_x_deadlock, .x_homeward = g_x_homeward,
        .x_outward = g_x_outward, .y_approaching = g_y_approaching,
        .y_at_target = g_y_at_target, .y_off_target = g_y_off_target, .on_instant = on_instant,
        .trace = NULL,
    };
    result_t res;
    r->net = &net3;
    r->inject_eof = inject_eof3;
    r->inject_more = inject_more3;
    r->now = now3;
    r->calling_duration = dur3;
    RUN_NET(robot3, ROBOT3, net3);
    return res;
}

/* ------------------------------------------------------------------ component files */

static component_t records[MAX_COMPONENTS];

/* Read a `feeder,x,y` CSV file; returns the number of records, or -1 with a message. */
static int read_components(const char *path, component_t *out, int max)
{
    char line[256];
    int n = 0, lineno = 0;
    FILE *f = fopen(path, "r");
    if (f == NULL) {
        fprintf(stderr, "%s: cannot read the component file\n", path);
        return -1;
    }
    while (fgets(line, (int)sizeof line, f) != NULL) {
        component_t c;
        char extra;
        lineno++;
        if (lineno == 1) {
            if (strncmp(line, "feeder,x,y", 10) != 0) {
                fprintf(stderr, "%s:1: expected the header 'feeder,x,y'\n", path);
                fclose(f);
                return -1;
            }
            continue;
        }
        if (line[0] == '\n' || line[0] == '\r' || line[0] == '\0') {
            continue;
        }
        if (sscanf(line, "%d,%d,%d %c", &c.feeder, &c.x, &c.y, &extra) != 3 || n >= max
            || c.feeder < 0 || c.feeder >= FEEDERS || px_to_step(c.x) < PCB_X0
            || px_to_step(c.x) > PCB_X1 || px_to_step(c.y) < PCB_Y0 || px_to_step(c.y) > PCB_Y1) {
            fprintf(stderr, "%s:%d: bad component record\n", path, lineno);
            fclose(f);
            return -1;
        }
        out[n++] = c;
    }
    fclose(f);
    return n;
}

static int run_one(int robot, const char *path, int n, int sd, int pcbs)
{
    static robot_t r;
    const uint32_t limit = (uint32_t)(2000 + 400 * n * pcbs);
    result_t res;
    robot_reset(&r, records, n, robot == 3 ? sd : -1);
    if (robot == 1) {
        res = run_robot1(&r, pcbs, limit);
    } else if (robot == 2) {
        res = run_robot2(&r, pcbs, limit);
    } else {
        res = run_robot3(&r, pcbs, limit);
    }
    printf("{\"robot\": %d, \"file\": \"%s\", \"components\": %d, \"sd\": %d, \"steps\": %lu, "
           "\"completed\": %s, \"collisions\": %d, \"out_of_range\": %d, \"placed\": %d, "
           "\"firings\": %lu, \"reason\": \"%s\", \"error\": \"%s\"}\n",
        robot, path, n, robot == 3 ? sd : -1, (unsigned long)res.steps,
        res.completed ? "true" : "false", r.collisions, r.out_of_range, r.placed,
        (unsigned long)res.firings, res.reason,
        r.error != NULL ? r.error : (res.status != 0 ? robot3_status_text(res.status) : ""));
    return res.completed ? 0 : 1;
}

int main(int argc, char **argv)
{
    if (argc >= 4 && strcmp(argv[1], "run") == 0) {
        const int robot = atoi(argv[2]);
        const int n = read_components(argv[3], records, MAX_COMPONENTS);
        const int sd = argc > 4 ? atoi(argv[4]) : 0;
        const int pcbs = argc > 5 ? atoi(argv[5]) : 1;
        if (n < 0 || robot < 1 || robot > 3 || sd < 0 || pcbs < 1) {
            fprintf(stderr, "usage: robot_host run 1|2|3 FILE [SD [PCBS]]\n");
            return 2;
        }
        return run_one(robot, argv[3], n, sd, pcbs);
    }
    if (argc >= 4 && strcmp(argv[1], "sweep") == 0) {
        const int sd_max = atoi(argv[2]);
        const clock_t t0 = clock();
        int i, sd, bad = 0;
        for (i = 3; i < argc; i++) {
            const int n = read_components(argv[i], records, MAX_COMPONENTS);
            if (n < 0) {
                return 2;
            }
            bad |= run_one(1, argv[i], n, 0, 1);
            bad |= run_one(2, argv[i], n, 0, 1);
            for (sd = 0; sd <= sd_max; sd++) {
                bad |= run_one(3, argv[i], n, sd, 1);
            }
        }
        fprintf(stderr, "sweep cpu seconds: %.6f\n", (double)(clock() - t0) / CLOCKS_PER_SEC);
        return bad;
    }
    fprintf(stderr, "usage: robot_host run 1|2|3 FILE [SD [PCBS]] | robot_host sweep SDMAX FILE...\n");
    return 2;
}
