/*
 * An arm with a VSA in every joint through the C ABI: the robot from a URDF, its
 * controller (any robot controller kind of the core, by its name: the spec text
 * `kind = "..."` of vst_robot_controller_create_from_spec) and the robot as a plant, in a 1 kHz loop with RK4 at 10 kHz. Every joint moves by AMPLITUDE rad
 * (a C4-smooth step from 0.2 s lasting 0.5 s, built here from its polynomial). Each
 * controller step is timed with CLOCK_MONOTONIC; prints the final link angles, the
 * largest |q - q_d| at the end and the step time p50 / p99 / max (us).
 *
 * --repeat T: the step repeats every T s, alternately up to AMPLITUDE and back to 0 (the arm
 * keeps moving through a long timing run). --lockstep K (K >= 2; 3 is a good choice): K
 * identical controller handles get the same sequence of measurements and references, copy
 * c replaying step k at loop iteration k + c LAG (--lag, default 1000); their commands must
 * be bit-identical (exit 1 otherwise). Each copy's step is timed, and the minimum over the
 * K copies is the step's own time without the host's interruptions (one rarely hits all K
 * runs of a step, ms apart); p50 / p99 / p99.9 / max of the raw times (copy 0) and of
 * these minima are printed. Memory is then locked where permitted (pin with taskset).
 *
 * --sampling-aware 1: the scheduled gains designed for the 1 kHz sampled loop (the spec's
 * `sampling_aware = true`; the paper's continuous design otherwise).
 *
 * --observer K: the collision observer (vst_observer_*, gain K 1/s, threshold --threshold T
 * N m, default 1) steps on every control tick's measurement before the controller, as a
 * real-time loop would run it; each observer step is timed too, and the largest |r| and
 * the detection (none on a collision-free move) are printed. It changes no command.
 *
 * usage: robot_loop URDF [--joint NAME] [--controller KIND (default modal)]
 *                        [--preset P] [--amplitude A] [--duration T] [--repeat T]
 *                        [--lockstep K] [--lag L] [--sampling-aware 0|1]
 *                        [--observer K] [--threshold T]
 */
#include "varistiff.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#define MAX_DOF 16
#define MAX_K 8

static int check(VstStatus s, const char *what) {
    if (s != VST_OK) {
        char msg[VST_ERROR_MESSAGE_CAPACITY];
        vst_last_error_message(msg, sizeof msg);
        fprintf(stderr, "robot_loop: %s: %s (%s)\n", what, msg, vst_status_name(s));
        return 1;
    }
    return 0;
}

/* The smooth step's normalised profile: s(u) = u^5 (126 - 420 u + 540 u^2 - 315 u^3
 * + 70 u^4) (C4: zero derivatives up to the 4th at both ends), and its derivatives. */
static void smooth_step(double t, double t0, double dur, double amp, VstReferenceSample *r) {
    double u = (t - t0) / dur;
    memset(r, 0, sizeof *r);
    if (u <= 0.0) return;
    if (u >= 1.0) {
        r->q = amp;
        return;
    }
    double c[10] = {0, 0, 0, 0, 0, 126, -420, 540, -315, 70};
    double d[5] = {0, 0, 0, 0, 0}; /* s, s', s'', s''', s'''' in u */
    for (int k = 0; k < 10; ++k) {
        double f = 1.0;
        for (int m = 0; m < 5 && m <= k; ++m) {
            d[m] += c[k] * f * pow(u, k - m);
            f *= (double)(k - m);
        }
    }
    r->q = amp * d[0];
    r->dq = amp * d[1] / dur;
    r->ddq = amp * d[2] / (dur * dur);
    r->d3q = amp * d[3] / (dur * dur * dur);
    r->d4q = amp * d[4] / (dur * dur * dur * dur);
}

/* The step of smooth_step repeated every `period` s, alternately up and back down. */
static void repeated_step(double t, double period, double t0, double dur, double amp,
                          VstReferenceSample *r) {
    long cycle = (long)floor(t / period);
    smooth_step(t - (double)cycle * period, t0, dur, amp, r);
    if (cycle % 2 == 1) { /* down: amp - s(t) */
        r->q = amp - r->q;
        r->dq = -r->dq;
        r->ddq = -r->ddq;
        r->d3q = -r->d3q;
        r->d4q = -r->d4q;
    }
}

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double pct(const double *sorted, size_t n, double p) {
    size_t i = (size_t)ceil(p * (double)n) - 1;
    return sorted[i < n ? i : n - 1];
}

/* One step's inputs and copy 0's command (tau_theta, sigma_d, theta_d, tau_d), kept for
 * the lagged copies. */
typedef struct {
    double t;
    double state[6 * MAX_DOF];
    VstReferenceSample refs[MAX_DOF];
    double out[4][MAX_DOF];
} Record;

/* Runs controller copy c on the step in `rec` and times it (us); copy 0 stores its command,
 * the others must reproduce it bit for bit (1 and a message if not, or on an error). */
static int replay(VstRobotController *ctrl, Record *rec, int c, size_t n, double *us) {
    double out[4][MAX_DOF];
    double *st = rec->state;
    VstRobotMeasurement m = {sizeof(VstRobotMeasurement), n, rec->t, st, st + 3 * n,
                             st + n, st + 4 * n, st + 2 * n};
    VstRobotCommand cmd = {sizeof(VstRobotCommand), n, out[0], out[1], out[2], out[3]};
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    VstStatus s = vst_robot_controller_step(ctrl, &m, rec->refs, n, &cmd);
    clock_gettime(CLOCK_MONOTONIC, &b);
    if (check(s, "step")) return 1;
    *us = (double)(b.tv_sec - a.tv_sec) * 1e6 + (double)(b.tv_nsec - a.tv_nsec) * 1e-3;
    for (int k = 0; k < 4; ++k) {
        if (c == 0) {
            memcpy(rec->out[k], out[k], n * sizeof(double));
        } else if (memcmp(rec->out[k], out[k], n * sizeof(double)) != 0) {
            fprintf(stderr, "robot_loop: lockstep broken: copy %d differs from copy 0 at t = %g\n",
                    c, rec->t);
            return 1;
        }
    }
    return 0;
}

/* One observer step on the measurement in `rec`, timed (us); keeps the largest |r| and the
 * step of the first detection. */
static int observe(VstObserver *obs, const Record *rec, size_t n, double *us, double *r_max,
                   long *detected_at, long k) {
    const double *st = rec->state;
    VstRobotMeasurement m = {sizeof(VstRobotMeasurement), n, rec->t, st, st + 3 * n,
                             st + n, st + 4 * n, st + 2 * n};
    double r[MAX_DOF];
    int32_t detected = 0;
    struct timespec a, b;
    clock_gettime(CLOCK_MONOTONIC, &a);
    VstStatus s = vst_observer_step(obs, &m, r, n, &detected);
    clock_gettime(CLOCK_MONOTONIC, &b);
    if (check(s, "observer step")) return 1;
    *us = (double)(b.tv_sec - a.tv_sec) * 1e6 + (double)(b.tv_nsec - a.tv_nsec) * 1e-3;
    for (size_t i = 0; i < n; ++i) *r_max = fmax(*r_max, fabs(r[i]));
    if (detected && *detected_at < 0) *detected_at = k;
    return 0;
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: robot_loop URDF [--joint NAME] [--controller KIND] "
                        "[--preset P] [--amplitude A] [--duration T]\n");
        return 2;
    }
    const char *urdf = argv[1], *joint_name = "vs_joint", *kind_name = "modal";
    double preset = 0.5, amplitude = 0.2, duration = 1.5, repeat = 0.0;
    double observer_gain = 0.0, observer_threshold = 1.0; /* gain 0: no observer */
    int k_copies = 1, sampling_aware = 0;
    long lag = 1000;
    for (int i = 2; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--joint")) joint_name = argv[i + 1];
        else if (!strcmp(argv[i], "--controller")) kind_name = argv[i + 1];
        else if (!strcmp(argv[i], "--preset")) preset = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--amplitude")) amplitude = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--duration")) duration = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--repeat")) repeat = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--lockstep")) k_copies = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--lag")) lag = atol(argv[i + 1]);
        else if (!strcmp(argv[i], "--sampling-aware")) sampling_aware = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--observer")) observer_gain = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--threshold")) observer_threshold = atof(argv[i + 1]);
        else {
            fprintf(stderr, "robot_loop: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    if (!(observer_gain >= 0.0) || !(observer_threshold > 0.0)) {
        fprintf(stderr, "robot_loop: --observer >= 0 (1/s), --threshold > 0 (N m)\n");
        return 2;
    }
    if (k_copies < 1 || k_copies > MAX_K || !(repeat >= 0.0) || lag < 0 || lag > 100000) {
        fprintf(stderr, "robot_loop: --lockstep in 1 to %d, --repeat >= 0, --lag in 0 to "
                        "100000\n", MAX_K);
        return 2;
    }
    /* the controller's spec: its kind by name, the paper's design */
    char spec[128];
    if (snprintf(spec, sizeof spec, "kind = \"%s\"\ndesign = \"paper\"\nsampling_aware = %s\n",
                 kind_name, sampling_aware ? "true" : "false") >= (int)sizeof spec) {
        fprintf(stderr, "robot_loop: --controller %s is too long\n", kind_name);
        return 2;
    }

    VstJoint *joint = NULL;
    VstRobot *robot = NULL;
    VstRobotController *ctrl[MAX_K] = {NULL};
    VstRobotPlant *plant = NULL;
    VstObserver *observer = NULL;
    double *times = NULL, *mins = NULL, *tc[MAX_K] = {NULL}, *otimes = NULL;
    double r_max = 0.0;
    long detected_at = -1;
    Record *ring = NULL;
    int rc = 1;
    size_t n = 0;
    if (check(vst_joint_create_builtin(joint_name, &joint), "joint")) goto done;
    if (check(vst_urdf_dof(urdf, &n), "urdf")) goto done;
    if (n > MAX_DOF) {
        fprintf(stderr, "robot_loop: %s has %zu joints, more than %d\n", urdf, n, MAX_DOF);
        goto done;
    }
    {
        const VstJoint *joints[MAX_DOF];
        for (size_t i = 0; i < n; ++i) joints[i] = joint;
        if (check(vst_robot_create(urdf, joints, n, VST_MODEL_FULL, &robot), "robot")) goto done;
    }
    if (check(vst_robot_dof(robot, &n), "dof")) goto done;

    double sigma[MAX_DOF], state[6 * MAX_DOF] = {0};
    double s = 0.0;
    if (check(vst_joint_sigma_from_fraction(joint, preset, &s), "preset")) goto done;
    for (size_t i = 0; i < n; ++i) {
        sigma[i] = s;
        state[2 * n + i] = s;
    }
    /* the core's rates and plant settings (control 1 kHz, RK4 at 10 kHz) */
    double dt = 0.0, physics_dt = 0.0;
    if (check(vst_sim_defaults(&dt, &physics_dt), "defaults")) goto done;
    VstRobotPlantConfig plant_config;
    if (check(vst_robot_plant_config_default(&plant_config), "plant config")) goto done;
    for (int c = 0; c < k_copies; ++c) {
        VstStatus st = vst_robot_controller_create_from_spec(robot, spec, sigma, NULL, n, dt,
                                                             &ctrl[c]);
        if (check(st, "controller")) goto done;
    }
    if (check(vst_robot_plant_create_with_config(robot, state, 6 * n, &plant_config, &plant),
              "plant"))
        goto done;
    if (observer_gain > 0.0) {
        double gain[MAX_DOF], thr[MAX_DOF];
        for (size_t i = 0; i < n; ++i) {
            gain[i] = observer_gain;
            thr[i] = observer_threshold;
        }
        if (check(vst_observer_create(robot, gain, thr, n, &observer), "observer")) goto done;
    }

    const long periods = (long)floor(duration / dt + 1e-9);
    const long np = periods + 1, ring_n = (long)(k_copies - 1) * lag + 1;
    for (int c = 0; c < k_copies; ++c) {
        tc[c] = malloc(sizeof(double) * (size_t)np);
        if (!tc[c]) goto done;
    }
    times = tc[0];
    mins = malloc(sizeof(double) * (size_t)np);
    otimes = malloc(sizeof(double) * (size_t)np);
    ring = malloc(sizeof(Record) * (size_t)ring_n);
    if (!mins || !otimes || !ring) goto done;
    int locked = k_copies > 1 && mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
    for (int c = 0; c < k_copies; ++c) memset(tc[c], 0, sizeof(double) * (size_t)np);
    memset(mins, 0, sizeof(double) * (size_t)np); /* touch the pages */
    memset(otimes, 0, sizeof(double) * (size_t)np);
    memset(ring, 0, sizeof(Record) * (size_t)ring_n);
    for (long k = 0; k <= periods; ++k) {
        double t = (double)k * dt;
        if (check(vst_robot_plant_state(plant, state, 6 * n, NULL), "state")) goto done;
        Record *rec = &ring[k % ring_n];
        rec->t = t;
        memcpy(rec->state, state, sizeof(double) * 6 * n);
        for (size_t i = 0; i < n; ++i) {
            if (repeat > 0.0) repeated_step(t, repeat, 0.2, 0.5, amplitude, &rec->refs[i]);
            else smooth_step(t, 0.2, 0.5, amplitude, &rec->refs[i]);
        }
        if (observer && observe(observer, rec, n, &otimes[k], &r_max, &detected_at, k))
            goto done;
        if (replay(ctrl[0], rec, 0, n, &tc[0][k])) goto done;
        if (k < periods &&
            check(vst_robot_plant_advance(plant, rec->out[0], rec->out[1], n, dt), "advance"))
            goto done;
        /* copy c replays step k - c lag: the same inputs, some ms later */
        for (int c = 1; c < k_copies; ++c) {
            long j = k - (long)c * lag;
            if (j >= 0 && replay(ctrl[c], &ring[j % ring_n], c, n, &tc[c][j])) goto done;
        }
    }
    for (int c = 1; c < k_copies; ++c) { /* the copies' last steps */
        long j0 = np - (long)c * lag;
        for (long j = j0 < 0 ? 0 : j0; j < np; ++j)
            if (replay(ctrl[c], &ring[j % ring_n], c, n, &tc[c][j])) goto done;
    }
    long worst_k = 0;
    for (long k = 0; k < np; ++k) {
        mins[k] = tc[0][k];
        for (int c = 1; c < k_copies; ++c) mins[k] = fmin(mins[k], tc[c][k]);
        if (mins[k] > mins[worst_k]) worst_k = k;
    }
    double worst_us[MAX_K];
    for (int c = 0; c < k_copies; ++c) worst_us[c] = tc[c][worst_k];
    double err = 0.0;
    printf("q_final");
    for (size_t i = 0; i < n; ++i) {
        printf(" %.12f", state[n + i]);
        err = fmax(err, fabs(state[n + i] - amplitude));
    }
    qsort(times, (size_t)(periods + 1), sizeof(double), cmp);
    printf("\nmax_abs_error %.3e\n", err);
    printf("step_us p50 %.2f p99 %.2f max %.2f (%s, %zu joints, %ld steps)\n",
           times[(periods + 1) / 2], times[(long)(0.99 * (double)periods)], times[periods],
           kind_name, n, periods + 1);
    if (observer) {
        qsort(otimes, (size_t)np, sizeof(double), cmp);
        printf("observer_us p50 %.2f p99 %.2f max %.2f (gain %g 1/s, threshold %g N m); "
               "max_abs_residual %.12e N m; detected %s",
               pct(otimes, (size_t)np, 0.5), pct(otimes, (size_t)np, 0.99), otimes[np - 1],
               observer_gain, observer_threshold, r_max, detected_at < 0 ? "no" : "at step");
        if (detected_at >= 0) printf(" %ld", detected_at);
        printf("\n");
    }
    if (k_copies > 1) {
        qsort(mins, (size_t)np, sizeof(double), cmp);
        printf("lockstep %d, lag %ld (mlockall %s): every step's commands bit-identical\n",
               k_copies, lag, locked ? "yes" : "no");
        printf("raw     p50 %.3f p99 %.3f p99.9 %.3f max %.3f us\n", pct(times, (size_t)np, 0.5),
               pct(times, (size_t)np, 0.99), pct(times, (size_t)np, 0.999), times[np - 1]);
        printf("minimum p50 %.3f p99 %.3f p99.9 %.3f max %.3f us (largest at step %ld:",
               pct(mins, (size_t)np, 0.5), pct(mins, (size_t)np, 0.99),
               pct(mins, (size_t)np, 0.999), mins[np - 1], worst_k);
        for (int c = 0; c < k_copies; ++c) printf(" %.3f", worst_us[c]);
        printf(")\n");
    }
    rc = 0;
done:
    for (int c = 0; c < k_copies; ++c) free(tc[c]);
    free(mins);
    free(otimes);
    free(ring);
    vst_observer_destroy(&observer);
    vst_robot_plant_destroy(&plant);
    for (int c = 0; c < k_copies; ++c) vst_robot_controller_destroy(&ctrl[c]);
    vst_robot_destroy(&robot);
    vst_joint_destroy(&joint);
    return rc;
}
