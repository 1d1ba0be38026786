/*
 * Worst-case timing of vst_controller_step: N controller steps (default 10^6) across
 * presets, gravity loads, bound-active gain designs, cold steps (the controller reset before
 * every second step) and adversarial measurements, each timed with CLOCK_MONOTONIC. Prints
 * p50, p99, p99.9 and max (us), overall and per scenario. Pins itself to one core, locks its
 * memory and asks for SCHED_FIFO where it may (each reported; it runs without them, noting
 * that the figures then include preemption by other processes). Also prints the time of each
 * scenario's controller create (it builds the bounded scheduler's start table).
 *
 * Lockstep (--lockstep K, K >= 2; 3 is a good choice): every scenario runs K identical
 * controller handles fed the same sequence of measurements and references. They are
 * deterministic, so their commands must be bit-identical (checked every step: exit 1
 * otherwise). Copy c replays step i at loop iteration i + c LAG (--lag, default 1000
 * iterations, some ms apart), between the other work of the loop as copy 0 runs it. Each
 * copy's step is timed; the step's own time is the minimum over the K copies, since an
 * interruption or slowdown by the host (another process, the kernel, the hypervisor) rarely
 * hits all K runs of one step so far apart. Both the raw times (copy 0, what a single
 * handle sees) and the per-step minima are reported, with the steps of the largest minima.
 *
 * usage: rt_timing [--steps N] [--cpu C] [--budget B] [--lockstep K] [--lag L] [--fifo 1]
 *                  [--only S]
 *        (B = 0: the unbounded optimiser; S: run scenario S (0-based) alone, for profiling)
 */
#include "varistiff.h"

#include <math.h>
#include <sched.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#define N_SCEN 10
#define MAX_K 8
#define N_WORST 5
#define DEFAULT_LAG 1000

typedef struct {
    const char *name;
    const char *joint;
    double preset;
    double mgl;         /* gravity load m g l (N m) on plant and controller */
    double bound_frac;  /* kd, ks upper bounds at this fraction of the free design (0: none) */
    int adversarial;    /* every 4th step a random, extreme measurement */
    int cold;           /* the controller reset before every 2nd step: no warm start */
} Scenario;

static const Scenario SCEN[N_SCEN] = {
    {"vs_joint 10%", "vs_joint", 0.1, 0.0, 0.0, 0, 0},
    {"vs_joint 100%", "vs_joint", 1.0, 0.0, 0.0, 0, 0},
    {"vs_joint 50% load 5 Nm", "vs_joint", 0.5, 5.0, 0.0, 0, 0},
    {"vs_joint 10% bounds 0.3", "vs_joint", 0.1, 0.0, 0.3, 0, 0},
    {"vs_joint 100% bounds 0.2 load", "vs_joint", 1.0, 5.0, 0.2, 0, 0},
    {"qa_joint 30% bounds 0.25", "qa_joint", 0.3, 2.0, 0.25, 0, 0},
    {"vs_joint 50% adversarial", "vs_joint", 0.5, 2.0, 0.0, 1, 0},
    {"qa_joint 10% bounds adversarial", "qa_joint", 0.1, 0.0, 0.3, 1, 0},
    {"vs_joint 10% bounds 0.3 cold", "vs_joint", 0.1, 0.0, 0.3, 0, 1},
    {"qa_joint 30% bounds cold advers.", "qa_joint", 0.3, 2.0, 0.25, 1, 1},
};

typedef struct {
    VstJoint *joint;
    VstController *ctrl[MAX_K]; /* K identical copies (lockstep); ctrl[0] drives the plant */
    VstPlant *plant;
    VstCommand cmd;
    double sigma, pm;
    double create_ms; /* time of vst_controller_create_state_feedback (copy 0) */
    uint32_t k;
} Loop;

/* One step's inputs and copy 0's result, kept for the lagged copies. */
typedef struct {
    VstMeasurement m;
    VstReferenceSample r;
    VstCommand cmd;
    VstStatus st;
    int scen, cold;
} Record;

static uint64_t rng = 0x9e3779b97f4a7c15ull;
static double urand(void) { /* xorshift64*, uniform in [0, 1) */
    rng ^= rng >> 12;
    rng ^= rng << 25;
    rng ^= rng >> 27;
    return (double)((rng * 2685821657736338717ull) >> 11) * (1.0 / 9007199254740992.0);
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double pct(const double *sorted, size_t n, double p) {
    size_t i = (size_t)ceil(p * (double)n) - 1;
    return sorted[i < n ? i : n - 1];
}

static int die(const char *what, VstStatus s) {
    char msg[VST_ERROR_MESSAGE_CAPACITY];
    vst_last_error_message(msg, sizeof msg);
    fprintf(stderr, "rt_timing: %s: %s: %s\n", what, vst_status_name((int32_t)s), msg);
    return 2;
}

#define TRY(call)                                                                          \
    do {                                                                                   \
        VstStatus st_ = (call);                                                            \
        if (st_ != VST_OK) return die(#call, st_);                                         \
    } while (0)

static int setup(Loop *l, const Scenario *s, long budget, int k_copies) {
    TRY(vst_joint_create_builtin(s->joint, &l->joint));
    TRY(vst_joint_sigma_from_fraction(l->joint, s->preset, &l->sigma));
    VstControllerConfig cc;
    /* the paper's design (its kd, ks > 0: the bound scenarios cap them) */
    TRY(vst_controller_config_design(l->joint, VST_DESIGN_PAPER, &cc));
    cc.sigma = l->sigma;
    cc.mgl = s->mgl;
    if (budget >= 0) cc.eval_budget = (uint32_t)budget;
    if (s->bound_frac > 0.0) {
        double tau, k;
        TRY(vst_joint_spring(l->joint, 0.0, l->sigma, &tau, &k));
        VstGains free_gains;
        TRY(vst_design_gains_at(l->joint, &cc, k, 0.0, &free_gains));
        cc.gains_max.kd = s->bound_frac * free_gains.kd;
        cc.gains_max.ks = s->bound_frac * free_gains.ks;
    }
    struct timespec a, b; /* create builds the bounded scheduler's start table: timed */
    clock_gettime(CLOCK_MONOTONIC, &a);
    TRY(vst_controller_create_state_feedback(l->joint, &cc, &l->ctrl[0]));
    clock_gettime(CLOCK_MONOTONIC, &b);
    l->create_ms = (double)(b.tv_sec - a.tv_sec) * 1e3 + (double)(b.tv_nsec - a.tv_nsec) * 1e-6;
    for (int c = 1; c < k_copies; c++)
        TRY(vst_controller_create_state_feedback(l->joint, &cc, &l->ctrl[c]));
    VstPlantConfig pc;
    TRY(vst_plant_config_default(&pc));
    if (s->mgl > 0.0) {
        pc.gravity_mass = 1.0;
        pc.gravity_com = s->mgl / 9.81;
        pc.gravity_g = 9.81;
    }
    TRY(vst_plant_create(l->joint, &pc, &l->plant));
    VstState s0 = {0.0, 0.0, l->sigma, 0.0, 0.0, 0.0};
    TRY(vst_plant_set_state(l->plant, &s0, 0.0));
    double lo, hi, st;
    TRY(vst_joint_sigma_range(l->joint, &lo, &hi, &st));
    l->pm = 0.2; /* both built-ins used here have phi_max 0.2 rad */
    memset(&l->cmd, 0, sizeof l->cmd);
    l->cmd.sigma_d = l->sigma;
    l->k = 0;
    return 0;
}

/* Bit identity of two commands, field by field (the struct's padding is not compared). */
static int same_command(const VstCommand *a, const VstCommand *b) {
    return memcmp(a, b, offsetof(VstCommand, bounds_active)) == 0 &&
           a->bounds_active == b->bounds_active;
}

/* FNV-1a over bytes: a fingerprint of every command, to compare builds bit for bit. */
static uint64_t fnv1a(uint64_t h, const void *p, size_t n) {
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) h = (h ^ b[i]) * 0x100000001b3ull;
    return h;
}

/* Runs copy c of the step in `rec` (reset first for a cold step) and times it; copy 0
 * stores its result, the others must reproduce it bit for bit (1 and a message if not). */
static int run_copy(Loop *loops, Record *rec, int c, double *us) {
    Loop *l = &loops[rec->scen];
    if (rec->cold) vst_controller_reset(l->ctrl[c]);
    VstCommand cmd;
    memset(&cmd, 0, sizeof cmd);
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    VstStatus st = vst_controller_step(l->ctrl[c], &rec->m, &rec->r, &cmd);
    clock_gettime(CLOCK_MONOTONIC, &b);
    *us = (double)(b.tv_sec - a.tv_sec) * 1e6 + (double)(b.tv_nsec - a.tv_nsec) * 1e-3;
    if (c == 0) {
        rec->st = st;
        rec->cmd = cmd;
    } else if (st != rec->st || !same_command(&cmd, &rec->cmd)) {
        fprintf(stderr,
                "rt_timing: lockstep broken: copy %d differs from copy 0 (%s): status %s vs %s, "
                "tau_theta %.17g vs %.17g\n",
                c, SCEN[rec->scen].name, vst_status_name((int32_t)st),
                vst_status_name((int32_t)rec->st), cmd.tau_theta, rec->cmd.tau_theta);
        return 1;
    }
    return 0;
}

static void print_table(const char *title, double *const per[N_SCEN], const size_t n_per[N_SCEN],
                        double *all, long steps) {
    printf("%s\n%-34s %9s %9s %9s %9s %9s\n", title, "scenario", "steps", "p50 us", "p99 us",
           "p99.9 us", "max us");
    for (int s = 0; s < N_SCEN; s++) {
        if (n_per[s] == 0) continue;
        qsort(per[s], n_per[s], sizeof(double), cmp);
        printf("%-34s %9zu %9.3f %9.3f %9.3f %9.3f\n", SCEN[s].name, n_per[s],
               pct(per[s], n_per[s], 0.5), pct(per[s], n_per[s], 0.99),
               pct(per[s], n_per[s], 0.999), per[s][n_per[s] - 1]);
    }
    qsort(all, (size_t)steps, sizeof *all, cmp);
    printf("%-34s %9ld %9.3f %9.3f %9.3f %9.3f\n", "all", steps, pct(all, (size_t)steps, 0.5),
           pct(all, (size_t)steps, 0.99), pct(all, (size_t)steps, 0.999), all[steps - 1]);
}

int main(int argc, char **argv) {
    long steps = 1000000, budget = -1, lag = DEFAULT_LAG;
    int cpu = -1, want_fifo = 0, k_copies = 1, only = -1;
    for (int i = 1; i < argc; i += 2) {
        if (i + 1 >= argc) {
            fprintf(stderr, "rt_timing: option %s needs a value\n", argv[i]);
            return 2;
        }
        if (!strcmp(argv[i], "--steps")) steps = atol(argv[i + 1]);
        else if (!strcmp(argv[i], "--cpu")) cpu = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--budget")) budget = atol(argv[i + 1]);
        else if (!strcmp(argv[i], "--fifo")) want_fifo = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--lockstep")) k_copies = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--only")) only = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--lag")) lag = atol(argv[i + 1]);
        else {
            fprintf(stderr, "rt_timing: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    if (only < -1 || only >= N_SCEN) {
        fprintf(stderr, "rt_timing: --only %d outside 0 to %d\n", only, N_SCEN - 1);
        return 2;
    }
    if (lag < 0 || lag > 100000) {
        fprintf(stderr, "rt_timing: --lag %ld outside 0 to 100000\n", lag);
        return 2;
    }
    if (k_copies < 1 || k_copies > MAX_K) {
        fprintf(stderr, "rt_timing: --lockstep %d outside 1 to %d\n", k_copies, MAX_K);
        return 2;
    }
    if (steps < N_SCEN) steps = N_SCEN;
    long ncpu = sysconf(_SC_NPROCESSORS_ONLN);
    if (cpu < 0) cpu = (int)(ncpu > 0 ? ncpu - 1 : 0);
    cpu_set_t set;
    CPU_ZERO(&set);
    CPU_SET(cpu, &set);
    int pinned = sched_setaffinity(0, sizeof set, &set) == 0;
    struct sched_param sp = {.sched_priority = 80};
    int fifo = want_fifo && sched_setscheduler(0, SCHED_FIFO, &sp) == 0;

    /* everything allocated before the loop; then memory is locked */
    double *us[MAX_K];                                   /* each copy's time per step */
    for (int c = 0; c < k_copies; c++) us[c] = malloc((size_t)steps * sizeof(double));
    double *mins = malloc((size_t)steps * sizeof *mins); /* minimum over the K copies */
    unsigned char *scen_of = malloc((size_t)steps), *cold_of = malloc((size_t)steps);
    long ring_n = (long)(k_copies - 1) * lag + 1;
    Record *ring = malloc((size_t)ring_n * sizeof *ring);
    double *per_raw[N_SCEN], *per_min[N_SCEN];
    size_t n_per[N_SCEN] = {0};
    long cap = only >= 0 ? steps : steps / N_SCEN + 100;
    for (int s = 0; s < N_SCEN; s++) {
        per_raw[s] = malloc((size_t)cap * sizeof(double));
        per_min[s] = malloc((size_t)cap * sizeof(double));
    }
    Loop loops[N_SCEN];
    memset(loops, 0, sizeof loops);
    for (int s = 0; s < N_SCEN; s++)
        if (setup(&loops[s], &SCEN[s], budget, k_copies)) return 2;
    int locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    for (int c = 0; c < k_copies; c++) memset(us[c], 0, (size_t)steps * sizeof(double));
    memset(mins, 0, (size_t)steps * sizeof *mins); /* touch the pages */
    memset(scen_of, 0, (size_t)steps);
    memset(cold_of, 0, (size_t)steps);
    memset(ring, 0, (size_t)ring_n * sizeof *ring);
    for (int s = 0; s < N_SCEN; s++) {
        memset(per_raw[s], 0, (size_t)cap * sizeof(double));
        memset(per_min[s], 0, (size_t)cap * sizeof(double));
    }
    printf("rt_timing: %ld steps, cpu %d pinned %s, SCHED_FIFO %s, mlockall %s, budget %s, "
           "lockstep %d lag %ld\n",
           steps, cpu, pinned ? "yes" : "no",
           fifo ? "yes" : (want_fifo ? "no (not permitted)" : "no (not asked)"),
           locked ? "yes" : "no (not permitted)", budget < 0 ? "default" : "given", k_copies,
           lag);

    printf("controller create (ms, per scenario):");
    for (int s = 0; s < N_SCEN; s++) printf(" %.1f", loops[s].create_ms);
    printf("\n");

    const VstReference ref = {VST_REFERENCE_SMOOTH_STEP, 0.0, 0.3, 0.2, 0.3, 0.0, 0.0};
    const double control_dt = 1e-3, physics_dt = 1e-4;
    long errors = 0, cold_steps = 0;
    uint64_t fingerprint = 0xcbf29ce484222325ull;
    for (long i = 0; i < steps; i++) {
        /* round robin in blocks of 100 steps: each loop keeps its warm start */
        int s = only >= 0 ? only : (int)((i / 100) % N_SCEN);
        Loop *l = &loops[s];
        double t = (double)(l->k % 2000) * control_dt; /* a step every 2 s */
        if (l->k % 2000 == 0) {
            VstState s0 = {0.0, 0.0, l->sigma, 0.0, 0.0, 0.0};
            vst_plant_set_state(l->plant, &s0, 0.0);
            l->cmd.tau_theta = 0.0;
        }
        Record *rec = &ring[i % ring_n];
        rec->scen = s;
        rec->cold = SCEN[s].cold && (l->k % 2 == 1);
        scen_of[i] = (unsigned char)s;
        cold_of[i] = (unsigned char)rec->cold;
        cold_steps += rec->cold;
        vst_reference_sample(&ref, t, &rec->r);
        vst_plant_measure(l->plant, t, &rec->m);
        int adv = SCEN[s].adversarial && (i % 4 == 3);
        if (adv) {
            /* deflection near and beyond the limit, fast motion, any preset in range */
            rec->m.theta = rec->m.q + (2.2 * urand() - 1.1) * l->pm;
            rec->m.dtheta = (urand() - 0.5) * 200.0;
            rec->m.dq = (urand() - 0.5) * 200.0;
            rec->r.q += (urand() - 0.5) * 2.0;
            rec->r.ddq = (urand() - 0.5) * 100.0;
        }
        run_copy(loops, rec, 0, &us[0][i]);
        fingerprint = fnv1a(fingerprint, &rec->st, sizeof rec->st);
        if (rec->st == VST_OK) {
            fingerprint = fnv1a(fingerprint, &rec->cmd, offsetof(VstCommand, bounds_active));
            fingerprint = fnv1a(fingerprint, &rec->cmd.bounds_active, 1);
        }
        if (rec->st != VST_OK) {
            errors++;
        } else if (!adv) {
            l->cmd = rec->cmd;
        }
        vst_plant_apply_command(l->plant, &l->cmd, 0.0);
        if (vst_plant_step(l->plant, physics_dt, 10) != VST_OK) {
            VstState s0 = {0.0, 0.0, l->sigma, 0.0, 0.0, 0.0};
            vst_plant_set_state(l->plant, &s0, 0.0);
        }
        l->k++;
        /* copy c replays step i - c lag (its own handles see the same sequence of inputs) */
        for (int c = 1; c < k_copies; c++) {
            long j = i - (long)c * lag;
            if (j >= 0 && run_copy(loops, &ring[j % ring_n], c, &us[c][j])) return 1;
        }
    }
    for (int c = 1; c < k_copies; c++) { /* the copies' last steps */
        long j0 = steps - (long)c * lag;
        for (long j = j0 < 0 ? 0 : j0; j < steps; j++)
            if (run_copy(loops, &ring[j % ring_n], c, &us[c][j])) return 1;
    }
    for (long i = 0; i < steps; i++) {
        int s = scen_of[i];
        double mn = us[0][i];
        for (int c = 1; c < k_copies; c++) mn = fmin(mn, us[c][i]);
        mins[i] = mn;
        per_raw[s][n_per[s]] = us[0][i];
        per_min[s][n_per[s]++] = mn;
    }
    /* the steps of the largest minima, before the arrays are sorted */
    long worst[N_WORST];
    for (int j = 0; j < N_WORST; j++) worst[j] = -1;
    for (long i = 0; i < steps; i++) {
        for (int j = 0; j < N_WORST; j++) {
            if (worst[j] < 0 || mins[i] > mins[worst[j]]) {
                memmove(&worst[j + 1], &worst[j], (size_t)(N_WORST - 1 - j) * sizeof(long));
                worst[j] = i;
                break;
            }
        }
    }
    if (k_copies > 1) {
        printf("largest per-step minima (step, scenario, cold, each copy's us):\n");
        for (int j = 0; j < N_WORST && worst[j] >= 0; j++) {
            printf("  %8ld %-34s %d", worst[j], SCEN[scen_of[worst[j]]].name, cold_of[worst[j]]);
            for (int c = 0; c < k_copies; c++) printf(" %9.3f", us[c][worst[j]]);
            printf("\n");
        }
    }
    print_table(k_copies > 1 ? "raw step times (copy 0):" : "step times:", per_raw, n_per, us[0],
                steps);
    printf("p50 %.3f us, p99 %.3f us, p99.9 %.3f us, max %.3f us; %ld steps returned an error "
           "code, %ld cold steps; commands fingerprint %016llx\n",
           pct(us[0], (size_t)steps, 0.5), pct(us[0], (size_t)steps, 0.99),
           pct(us[0], (size_t)steps, 0.999), us[0][steps - 1], errors, cold_steps,
           (unsigned long long)fingerprint);
    if (k_copies > 1) {
        print_table("per-step minimum over the lockstep copies:", per_min, n_per, mins, steps);
        printf("lockstep %d, lag %ld: every step's %d commands bit-identical; minimum p50 %.3f "
               "us, p99 %.3f us, p99.9 %.3f us, max %.3f us\n",
               k_copies, lag, k_copies, pct(mins, (size_t)steps, 0.5),
               pct(mins, (size_t)steps, 0.99), pct(mins, (size_t)steps, 0.999), mins[steps - 1]);
    }
    for (int s = 0; s < N_SCEN; s++) {
        vst_plant_destroy(&loops[s].plant);
        for (int c = 0; c < k_copies; c++) vst_controller_destroy(&loops[s].ctrl[c]);
        vst_joint_destroy(&loops[s].joint);
        free(per_raw[s]);
        free(per_min[s]);
    }
    for (int c = 0; c < k_copies; c++) free(us[c]);
    free(mins);
    free(scen_of);
    free(cold_of);
    free(ring);
    return 0;
}
