/*
 * The observer's C ABI (vst_observer_*): a pulse-free hold gives a zero residual and no
 * detection, also through a band-pass; NULL, destroyed and wrong-type handles, gain <= 0, a
 * NaN threshold, bad band-pass corners and wrong sizes each return their error code,
 * and the automatic threshold of a zero residual is the rule's floor (0.05 N m),
 * vst_observer_step_torque fed the element's zero torque at rest keeps r zero, and a
 * NULL, short or NaN measured torque returns its error code,
 * never a crash. Run under valgrind memcheck by
 * `make check`. Usage: observer_errors ROBOT.urdf (two joints, e.g. planar_2r).
 * Exit status: 0 when every expectation holds, 1 otherwise.
 */
#include "varistiff.h"

#include <math.h>
#include <stdio.h>

static int failures = 0;

static void expect(const char *what, VstStatus got, VstStatus want) {
    if (got != want) {
        failures++;
        printf("FAIL %s: got %s, want %s\n", what, vst_status_name((int32_t)got),
               vst_status_name((int32_t)want));
    }
}

#define EXPECT(call, want) expect(#call, (call), (want))
#define N 2

int main(int argc, char **argv) {
    VstJoint *joint = NULL;
    VstRobot *robot = NULL;
    VstObserver *obs = NULL;
    double gain[N] = {50.0, 50.0}, thr[N] = {1.0, 1.0}, bad[N] = {0.0, 50.0};
    double nan_thr[N] = {NAN, 1.0}, zero[N] = {0.0, 0.0}, sigma[N] = {0.1, 0.1}, r[N];
    int32_t detected = -1;
    if (argc != 2) {
        fprintf(stderr, "usage: observer_errors ROBOT.urdf\n");
        return 2;
    }
    EXPECT(vst_joint_create_builtin("qa_joint", &joint), VST_OK);
    const VstJoint *joints[N] = {joint, joint};
    EXPECT(vst_robot_create(argv[1], joints, N, VST_MODEL_REDUCED, &robot), VST_OK);

    EXPECT(vst_observer_create(robot, bad, thr, N, &obs), VST_ERR_OUT_OF_RANGE);
    EXPECT(vst_observer_create(robot, gain, nan_thr, N, &obs), VST_ERR_NON_FINITE);
    EXPECT(vst_observer_create(robot, gain, thr, 3, &obs), VST_ERR_WRONG_SIZE);
    EXPECT(vst_observer_create(NULL, gain, thr, N, &obs), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_create(robot, gain, thr, N, &obs), VST_OK);

    VstRobotMeasurement m = {sizeof(VstRobotMeasurement), N, 0.0, zero, zero, zero, zero, sigma};
    for (int k = 0; k < 100; k++) {
        m.t = 1e-3 * k;
        EXPECT(vst_observer_step(obs, &m, r, N, &detected), VST_OK);
    }
    if (r[0] != 0.0 || r[1] != 0.0 || detected != 0) {
        printf("FAIL: at rest r = (%g, %g), detected %d\n", r[0], r[1], (int)detected);
        failures++;
    }
    EXPECT(vst_observer_step(obs, &m, r, 1, NULL), VST_ERR_WRONG_SIZE);
    EXPECT(vst_observer_step(obs, &m, NULL, N, NULL), VST_ERR_NULL_POINTER);

    /* a measured joint torque: at rest with zero deflection it is the element's, 0 */
    double nan_tau[N] = {0.0, NAN};
    m.t = 0.0995;
    EXPECT(vst_observer_step_torque(obs, &m, zero, N, r, N, &detected), VST_OK);
    if (r[0] != 0.0 || r[1] != 0.0 || detected != 0) {
        printf("FAIL: measured torque at rest r = (%g, %g)\n", r[0], r[1]);
        failures++;
    }
    m.t = 0.0996;
    EXPECT(vst_observer_step_torque(obs, &m, NULL, N, r, N, NULL), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_step_torque(obs, &m, zero, 1, r, N, NULL), VST_ERR_WRONG_SIZE);
    EXPECT(vst_observer_step_torque(obs, &m, zero, N, r, 3, NULL), VST_ERR_WRONG_SIZE);
    EXPECT(vst_observer_step_torque(obs, &m, nan_tau, N, r, N, NULL), VST_ERR_NON_FINITE);
    EXPECT(vst_observer_step_torque(obs, &m, zero, N, NULL, N, NULL), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_step_torque((VstObserver *)(void *)robot, &m, zero, N, r, N, NULL),
           VST_ERR_INVALID_HANDLE);
    VstDetection d = {sizeof(VstDetection), 0, 0.0, 0, 0.0, 0.0};
    EXPECT(vst_observer_detection(obs, &d), VST_OK);
    if (d.detected != 0) printf("FAIL: detection at rest\n"), failures++;
    EXPECT(vst_observer_reset((VstObserver *)(void *)robot), VST_ERR_INVALID_HANDLE);

    /* the band-pass: at rest the filtered residual is zero too; bad corners are refused */
    double f[N] = {1.0, 1.0};
    EXPECT(vst_observer_set_band(obs, 5.0, 100.0), VST_OK);
    for (int k = 1; k <= 20; k++) {
        m.t = 0.099 + 1e-3 * k; /* the observer's clock goes on */
        EXPECT(vst_observer_step(obs, &m, r, N, NULL), VST_OK);
    }
    EXPECT(vst_observer_filtered(obs, f, N), VST_OK);
    if (f[0] != 0.0 || f[1] != 0.0) printf("FAIL: filtered at rest (%g, %g)\n", f[0], f[1]), failures++;
    EXPECT(vst_observer_set_band(obs, -1.0, 10.0), VST_ERR_OUT_OF_RANGE);
    EXPECT(vst_observer_set_band(obs, 10.0, 5.0), VST_ERR_OUT_OF_RANGE);
    EXPECT(vst_observer_set_band(obs, NAN, 10.0), VST_ERR_OUT_OF_RANGE);
    EXPECT(vst_observer_filtered(obs, NULL, N), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_filtered(obs, f, 1), VST_ERR_WRONG_SIZE);
    EXPECT(vst_observer_set_band((VstObserver *)(void *)robot, 1.0, 10.0), VST_ERR_INVALID_HANDLE);
    EXPECT(vst_observer_set_band(obs, 0.0, INFINITY), VST_OK); /* removes it */

    /* the automatic threshold after a collision-free (here: resting) run, and g(q) */
    double a[N] = {0.0, 0.0}, g[N] = {1.0, 1.0};
    for (int k = 1; k <= 20; k++) {
        m.t = 0.2 + 1e-3 * k;
        EXPECT(vst_observer_step(obs, &m, r, N, NULL), VST_OK);
    }
    EXPECT(vst_observer_auto_threshold(obs, a, N), VST_OK);
    if (a[0] != 0.05 || a[1] != 0.05) printf("FAIL: auto threshold at rest (%g, %g)\n", a[0], a[1]), failures++;
    EXPECT(vst_observer_gravity(obs, g, N), VST_OK);
    if (!isfinite(g[0]) || !isfinite(g[1])) printf("FAIL: gravity not finite\n"), failures++;
    EXPECT(vst_observer_auto_threshold(obs, NULL, N), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_auto_threshold(obs, a, 1), VST_ERR_WRONG_SIZE);
    EXPECT(vst_observer_gravity(obs, NULL, N), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_gravity(obs, g, 3), VST_ERR_WRONG_SIZE);
    EXPECT(vst_observer_gravity((VstObserver *)(void *)robot, g, N), VST_ERR_INVALID_HANDLE);

    EXPECT(vst_observer_destroy(&obs), VST_OK);
    if (obs != NULL) printf("FAIL: destroy left the pointer\n"), failures++;
    EXPECT(vst_observer_step(obs, &m, r, N, NULL), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_step_torque(obs, &m, zero, N, r, N, NULL), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_detection(obs, &d), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_reset(obs), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_set_band(obs, 1.0, 10.0), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_filtered(obs, f, N), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_auto_threshold(obs, a, N), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_gravity(obs, g, N), VST_ERR_NULL_POINTER);
    EXPECT(vst_observer_destroy(&obs), VST_OK); /* double destroy: a no-op */
    EXPECT(vst_robot_destroy(&robot), VST_OK);
    EXPECT(vst_joint_destroy(&joint), VST_OK);
    printf("observer_errors: %d failures\n", failures);
    return failures ? 1 : 0;
}
