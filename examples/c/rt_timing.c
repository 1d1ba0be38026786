/*
 * Worst-case timing of vst_controller_step: N controller steps (default 10^6) across
 * presets, gravity loads, bound-active gain designs and adversarial measurements, each
 * timed with CLOCK_MONOTONIC. Prints p50, p99, p99.9 and max (us), overall and per
 * scenario. Pins itself to one core, locks its memory and asks for SCHED_FIFO where it
 * may (each reported; it runs without them, noting that the figures then include
 * preemption by other processes).
 *
 * usage: rt_timing [--steps N] [--cpu K] [--budget B]   (B = 0: the unbounded optimiser)
 */
#include "varistiff.h"

#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>
#include <unistd.h>

#define N_SCEN 8

typedef struct {
    const char *name;
    const char *joint;
    double preset;
    double mgl;         /* gravity load m g l (N m) on plant and controller */
    double bound_frac;  /* kd, ks upper bounds at this fraction of the free design (0: none) */
    int adversarial;    /* every 4th step a random, extreme measurement */
} Scenario;

static const Scenario SCEN[N_SCEN] = {
    {"vs_joint 10%", "vs_joint", 0.1, 0.0, 0.0, 0},
    {"vs_joint 100%", "vs_joint", 1.0, 0.0, 0.0, 0},
    {"vs_joint 50% load 5 Nm", "vs_joint", 0.5, 5.0, 0.0, 0},
    {"vs_joint 10% bounds 0.3", "vs_joint", 0.1, 0.0, 0.3, 0},
    {"vs_joint 100% bounds 0.2 load", "vs_joint", 1.0, 5.0, 0.2, 0},
    {"qa_joint 30% bounds 0.25", "qa_joint", 0.3, 2.0, 0.25, 0},
    {"vs_joint 50% adversarial", "vs_joint", 0.5, 2.0, 0.0, 1},
    {"qa_joint 10% bounds adversarial", "qa_joint", 0.1, 0.0, 0.3, 1},
};

typedef struct {
    VstJoint *joint;
    VstController *ctrl;
    VstPlant *plant;
    VstCommand cmd;
    double sigma, pm;
    uint32_t k;
} Loop;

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

static int setup(Loop *l, const Scenario *s, long budget) {
    TRY(vst_joint_create_builtin(s->joint, &l->joint));
    TRY(vst_joint_sigma_from_fraction(l->joint, s->preset, &l->sigma));
    VstControllerConfig cc;
    TRY(vst_controller_config_default(l->joint, &cc));
    cc.sigma = l->sigma;
    cc.mgl = s->mgl;
    if (budget >= 0) cc.eval_budget = (uint32_t)budget;
    if (s->bound_frac > 0.0) {
        double tau, k;
        TRY(vst_joint_spring(l->joint, 0.0, l->sigma, &tau, &k));
        VstGains free_gains;
        TRY(vst_design_fixed_gains(l->joint, &cc, k, 0.0, &free_gains));
        cc.gains_max.kd = s->bound_frac * free_gains.kd;
        cc.gains_max.ks = s->bound_frac * free_gains.ks;
    }
    TRY(vst_controller_create_state_feedback(l->joint, &cc, &l->ctrl));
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

int main(int argc, char **argv) {
    long steps = 1000000, budget = -1;
    int cpu = -1, want_fifo = 0;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--steps")) steps = atol(argv[i + 1]);
        else if (!strcmp(argv[i], "--cpu")) cpu = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--budget")) budget = atol(argv[i + 1]);
        else if (!strcmp(argv[i], "--fifo")) want_fifo = atoi(argv[i + 1]);
        else {
            fprintf(stderr, "rt_timing: unknown option %s\n", argv[i]);
            return 2;
        }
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
    double *dt = malloc((size_t)steps * sizeof *dt);
    double *per[N_SCEN];
    size_t n_per[N_SCEN] = {0};
    long cap = steps / N_SCEN + 1;
    for (int s = 0; s < N_SCEN; s++) per[s] = malloc((size_t)cap * sizeof(double));
    Loop loops[N_SCEN];
    for (int s = 0; s < N_SCEN; s++)
        if (setup(&loops[s], &SCEN[s], budget)) return 2;
    int locked = mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    memset(dt, 0, (size_t)steps * sizeof *dt); /* touch the pages */
    for (int s = 0; s < N_SCEN; s++) memset(per[s], 0, (size_t)cap * sizeof(double));
    printf("rt_timing: %ld steps, cpu %d pinned %s, SCHED_FIFO %s, mlockall %s, budget %s\n",
           steps, cpu, pinned ? "yes" : "no", fifo ? "yes" : (want_fifo ? "no (not permitted)" : "no (not asked)"),
           locked ? "yes" : "no (not permitted)", budget < 0 ? "default" : "given");

    const VstReference ref = {VST_REFERENCE_SMOOTH_STEP, 0.0, 0.3, 0.2, 0.3, 0.0, 0.0};
    const double control_dt = 1e-3, physics_dt = 1e-4;
    long errors = 0;
    for (long i = 0; i < steps; i++) {
        /* round robin in blocks of 100 steps: each loop keeps its warm start */
        int s = (int)((i / 100) % N_SCEN);
        Loop *l = &loops[s];
        double t = (double)(l->k % 2000) * control_dt; /* a step every 2 s */
        if (l->k % 2000 == 0) {
            VstState s0 = {0.0, 0.0, l->sigma, 0.0, 0.0, 0.0};
            vst_plant_set_state(l->plant, &s0, 0.0);
            l->cmd.tau_theta = 0.0;
        }
        VstReferenceSample r;
        VstMeasurement m;
        vst_reference_sample(&ref, t, &r);
        vst_plant_measure(l->plant, t, &m);
        int adv = SCEN[s].adversarial && (i % 4 == 3);
        if (adv) {
            /* deflection near and beyond the limit, fast motion, any preset in range */
            m.theta = m.q + (2.2 * urand() - 1.1) * l->pm;
            m.dtheta = (urand() - 0.5) * 200.0;
            m.dq = (urand() - 0.5) * 200.0;
            r.q += (urand() - 0.5) * 2.0;
            r.ddq = (urand() - 0.5) * 100.0;
        }
        VstCommand cmd;
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        VstStatus st = vst_controller_step(l->ctrl, &m, &r, &cmd);
        clock_gettime(CLOCK_MONOTONIC, &b);
        double us = (double)(b.tv_sec - a.tv_sec) * 1e6 + (double)(b.tv_nsec - a.tv_nsec) * 1e-3;
        dt[i] = us;
        per[s][n_per[s]++] = us;
        if (st != VST_OK) {
            errors++;
        } else if (!adv) {
            l->cmd = cmd;
        }
        vst_plant_apply_command(l->plant, &l->cmd, 0.0);
        if (vst_plant_step(l->plant, physics_dt, 10) != VST_OK) {
            VstState s0 = {0.0, 0.0, l->sigma, 0.0, 0.0, 0.0};
            vst_plant_set_state(l->plant, &s0, 0.0);
        }
        l->k++;
    }
    qsort(dt, (size_t)steps, sizeof *dt, cmp);
    printf("%-34s %9s %9s %9s %9s %9s\n", "scenario", "steps", "p50 us", "p99 us", "p99.9 us",
           "max us");
    for (int s = 0; s < N_SCEN; s++) {
        qsort(per[s], n_per[s], sizeof(double), cmp);
        printf("%-34s %9zu %9.3f %9.3f %9.3f %9.3f\n", SCEN[s].name, n_per[s],
               pct(per[s], n_per[s], 0.5), pct(per[s], n_per[s], 0.99),
               pct(per[s], n_per[s], 0.999), per[s][n_per[s] - 1]);
    }
    printf("%-34s %9ld %9.3f %9.3f %9.3f %9.3f\n", "all", steps, pct(dt, (size_t)steps, 0.5),
           pct(dt, (size_t)steps, 0.99), pct(dt, (size_t)steps, 0.999), dt[steps - 1]);
    printf("p50 %.3f us, p99 %.3f us, p99.9 %.3f us, max %.3f us; %ld steps returned an error code\n",
           pct(dt, (size_t)steps, 0.5), pct(dt, (size_t)steps, 0.99), pct(dt, (size_t)steps, 0.999),
           dt[steps - 1], errors);
    for (int s = 0; s < N_SCEN; s++) {
        vst_plant_destroy(&loops[s].plant);
        vst_controller_destroy(&loops[s].ctrl);
        vst_joint_destroy(&loops[s].joint);
        free(per[s]);
    }
    free(dt);
    return 0;
}
