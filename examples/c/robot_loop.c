/*
 * An arm with a VSA in every joint through the C ABI: the robot from a URDF, its
 * controller (decentralised or modal state feedback (12), fixed-gain or PD) and the robot
 * as a plant, in a 1 kHz loop with RK4 at 10 kHz. Every joint moves by AMPLITUDE rad
 * (a C4-smooth step from 0.2 s lasting 0.5 s, built here from its polynomial). Each
 * controller step is timed with CLOCK_MONOTONIC; prints the final link angles, the
 * largest |q - q_d| at the end and the step time p50 / p99 / max (us).
 *
 * usage: robot_loop URDF [--joint NAME] [--controller decentralised|modal|fixed|pd]
 *                        [--preset P] [--amplitude A] [--duration T]
 */
#include "varistiff.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define MAX_DOF 16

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

static int cmp(const void *a, const void *b) {
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

int main(int argc, char **argv) {
    if (argc < 2) {
        fprintf(stderr, "usage: robot_loop URDF [--joint NAME] [--controller KIND] "
                        "[--preset P] [--amplitude A] [--duration T]\n");
        return 2;
    }
    const char *urdf = argv[1], *joint_name = "vs_joint", *kind_name = "modal";
    double preset = 0.5, amplitude = 0.2, duration = 1.5;
    for (int i = 2; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--joint")) joint_name = argv[i + 1];
        else if (!strcmp(argv[i], "--controller")) kind_name = argv[i + 1];
        else if (!strcmp(argv[i], "--preset")) preset = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--amplitude")) amplitude = atof(argv[i + 1]);
        else if (!strcmp(argv[i], "--duration")) duration = atof(argv[i + 1]);
        else {
            fprintf(stderr, "robot_loop: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    uint32_t kind = !strcmp(kind_name, "decentralised") ? VST_ROBOT_DECENTRALISED
                    : !strcmp(kind_name, "modal")       ? VST_ROBOT_MODAL
                    : !strcmp(kind_name, "fixed")       ? VST_ROBOT_FIXED_GAIN
                    : !strcmp(kind_name, "pd")          ? VST_ROBOT_PD
                                                        : 99u;

    VstJoint *joint = NULL;
    VstRobot *robot = NULL;
    VstRobotController *ctrl = NULL;
    VstRobotPlant *plant = NULL;
    double *times = NULL;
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

    double sigma[MAX_DOF], state[6 * MAX_DOF] = {0}, tau[MAX_DOF], sigma_d[MAX_DOF];
    VstReferenceSample refs[MAX_DOF];
    double s = 0.0;
    if (check(vst_joint_sigma_from_fraction(joint, preset, &s), "preset")) goto done;
    for (size_t i = 0; i < n; ++i) {
        sigma[i] = s;
        state[2 * n + i] = s;
    }
    if (check(vst_robot_controller_create(robot, kind, sigma, NULL, n, &ctrl), "controller"))
        goto done;
    if (check(vst_robot_plant_create(robot, state, 6 * n, 1e-4, 0, &plant), "plant")) goto done;

    const double dt = 1e-3;
    const long periods = (long)floor(duration / dt + 1e-9);
    times = malloc(sizeof(double) * (size_t)(periods + 1));
    if (!times) goto done;
    VstRobotCommand cmd = {sizeof(VstRobotCommand), n, tau, sigma_d, NULL, NULL};
    for (long k = 0; k <= periods; ++k) {
        double t = (double)k * dt;
        if (check(vst_robot_plant_state(plant, state, 6 * n, NULL), "state")) goto done;
        for (size_t i = 0; i < n; ++i) smooth_step(t, 0.2, 0.5, amplitude, &refs[i]);
        VstRobotMeasurement m = {sizeof(VstRobotMeasurement), n, t, state, state + 3 * n,
                                 state + n, state + 4 * n, state + 2 * n};
        struct timespec a, b;
        clock_gettime(CLOCK_MONOTONIC, &a);
        VstStatus st = vst_robot_controller_step(ctrl, &m, refs, n, &cmd);
        clock_gettime(CLOCK_MONOTONIC, &b);
        if (check(st, "step")) goto done;
        times[k] = (double)(b.tv_sec - a.tv_sec) * 1e6 + (double)(b.tv_nsec - a.tv_nsec) * 1e-3;
        if (k < periods && check(vst_robot_plant_advance(plant, tau, sigma_d, n, dt), "advance"))
            goto done;
    }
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
    rc = 0;
done:
    free(times);
    vst_robot_plant_destroy(&plant);
    vst_robot_controller_destroy(&ctrl);
    vst_robot_destroy(&robot);
    vst_joint_destroy(&joint);
    return rc;
}
