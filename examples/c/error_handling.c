/*
 * The C ABI's error contract: NULL pointers, NaN and inf inputs, wrong struct sizes and
 * buffer lengths, destroyed and wrong-type handles, unknown names and out-of-range values
 * each return their error code with a message, never a crash. Run under valgrind
 * memcheck by `make check` (scripts/test.sh): an invalid read or write, or a leak, fails.
 * Exit status: 0 when every expectation holds, 1 otherwise.
 */
#include "varistiff.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int failures = 0;
static int checks = 0;

static void expect(const char *what, VstStatus got, VstStatus want) {
    char msg[VST_ERROR_MESSAGE_CAPACITY];
    size_t n = vst_last_error_message(msg, sizeof msg);
    checks++;
    if (got != want) {
        failures++;
        printf("FAIL %s: got %s, want %s (%s)\n", what, vst_status_name((int32_t)got),
               vst_status_name((int32_t)want), msg);
    } else if (want != VST_OK && n == 0) {
        failures++;
        printf("FAIL %s: %s without a message\n", what, vst_status_name((int32_t)got));
    } else if (want == VST_OK && n != 0) {
        failures++;
        printf("FAIL %s: success left the message \"%s\"\n", what, msg);
    }
}

#define EXPECT(call, want) expect(#call, (call), (want))

/* field by field: the struct's padding bytes are indeterminate */
static int same_command(const VstCommand *a, const VstCommand *b) {
    return a->tau_theta == b->tau_theta && a->sigma_d == b->sigma_d &&
           a->theta_d == b->theta_d && a->tau_d == b->tau_d && a->gains.kp == b->gains.kp &&
           a->gains.kd == b->gains.kd && a->gains.kt == b->gains.kt &&
           a->gains.ks == b->gains.ks && a->bounds_active == b->bounds_active;
}

int main(void) {
    VstJoint *joint = NULL, *joint2 = NULL;
    VstController *ctrl = NULL, *pd = NULL;
    VstPlant *plant = NULL;
    VstControllerConfig cc;
    VstPlantConfig pc;
    VstMeasurement m = {0.0, 0.0, 0.0, 0.0, 0.0, 0.02, 0.0};
    VstReferenceSample r = {0.0, 0.0, 0.0, 0.0, 0.0};
    VstCommand cmd;
    VstState st;
    double t, sigma;
    const size_t n_signals = vst_signal_count(); /* the length of a logged row */
    double *row = malloc(n_signals * sizeof *row);
    if (row == NULL) return 1;
    const double nan = NAN, inf = INFINITY;

    /* creation */
    EXPECT(vst_joint_create_builtin(NULL, &joint), VST_ERR_NULL_POINTER);
    EXPECT(vst_joint_create_builtin("vs_joint", NULL), VST_ERR_NULL_POINTER);
    EXPECT(vst_joint_create_builtin("no_such_joint", &joint), VST_ERR_UNKNOWN_NAME);
    if (joint != NULL) printf("FAIL: *out not NULL after a failed create\n"), failures++;
    EXPECT(vst_joint_create_builtin("vs_joint", &joint), VST_OK);
    /* a joint from its element spec text (TOML, any kind) */
    VstJoint *joint3 = NULL;
    const VstInertias in3 = {0.5, 0.5, 0.0, 0.0, 0.0, 100.0};
    EXPECT(vst_joint_create_from_spec(NULL, &in3, 100.0, &joint3), VST_ERR_NULL_POINTER);
    EXPECT(vst_joint_create_from_spec("kind = \"linear\"\nk = 300.0\n", &in3, 100.0, &joint3),
           VST_ERR_INVALID_ARGUMENT); /* phi_max missing */
    EXPECT(vst_joint_create_from_spec("kind = [", &in3, 100.0, &joint3),
           VST_ERR_INVALID_ARGUMENT); /* not TOML */
    EXPECT(vst_joint_create_from_spec("kind = \"linear\"\nk = -1.0\nphi_max = 0.3\n", &in3,
                                      100.0, &joint3),
           VST_ERR_OUT_OF_RANGE);
    if (joint3 != NULL) printf("FAIL: *out not NULL after a failed create\n"), failures++;
    VstInertias bad_in = in3;
    bad_in.j_q = -1.0;
    EXPECT(vst_joint_create_from_spec("kind = \"linear\"\nk = 300.0\nphi_max = 0.3\n", &bad_in,
                                      100.0, &joint3),
           VST_ERR_OUT_OF_RANGE); /* J_q < 0 */
    EXPECT(vst_joint_create_from_spec("kind = \"linear\"\nk = 300.0\nphi_max = 0.3\n", &in3,
                                      nan, &joint3),
           VST_ERR_OUT_OF_RANGE); /* tau_theta_max = NaN: must be > 0 */
    EXPECT(vst_joint_create_from_spec("kind = \"linear\"\nk = 300.0\nphi_max = 0.3\n", &in3,
                                      100.0, &joint2),
           VST_OK);
    EXPECT(vst_joint_create_from_spec("kind = \"linear\"\nk = 300.0\nphi_max = 0.3\n", &in3,
                                      100.0, &joint3),
           VST_OK);
    EXPECT(vst_joint_destroy(&joint3), VST_OK);
    EXPECT(vst_joint_sigma_from_fraction(joint, 1.5, &sigma), VST_ERR_OUT_OF_RANGE);
    EXPECT(vst_joint_sigma_from_fraction(joint, nan, &sigma), VST_ERR_NON_FINITE);
    EXPECT(vst_joint_sigma_from_fraction(joint, 0.1, NULL), VST_ERR_NULL_POINTER);
    EXPECT(vst_joint_sigma_from_fraction(joint, 0.1, &sigma), VST_OK);
    EXPECT(vst_joint_spring(joint, 5.0, sigma, &t, &t), VST_ERR_OUT_OF_RANGE);

    EXPECT(vst_controller_config_default(NULL, &cc), VST_ERR_NULL_POINTER);
    EXPECT(vst_controller_config_default(joint, NULL), VST_ERR_NULL_POINTER);
    EXPECT(vst_controller_config_default(joint, &cc), VST_OK);
    cc.sigma = sigma;
    cc.struct_size = 1;
    EXPECT(vst_controller_create_state_feedback(joint, &cc, &ctrl), VST_ERR_WRONG_SIZE);
    cc.struct_size = sizeof cc;
    cc.feed_forward = 7;
    EXPECT(vst_controller_create_state_feedback(joint, &cc, &ctrl), VST_ERR_INVALID_ARGUMENT);
    cc.feed_forward = VST_FEED_FORWARD_FULL;
    cc.sigma = 1.0; /* far outside the VS-Joint's preload range */
    EXPECT(vst_controller_create_state_feedback(joint, &cc, &ctrl), VST_ERR_OUT_OF_RANGE);
    cc.sigma = sigma;
    cc.eval_budget = 3; /* below the minimum of 8 */
    EXPECT(vst_controller_create_state_feedback(joint, &cc, &ctrl), VST_ERR_OUT_OF_RANGE);
    cc.eval_budget = 48;
    cc.gains_min.kd = nan;
    EXPECT(vst_controller_create_state_feedback(joint, &cc, &ctrl), VST_ERR_NON_FINITE);
    cc.gains_min.kd = 0.0;
    EXPECT(vst_controller_create_state_feedback(NULL, &cc, &ctrl), VST_ERR_NULL_POINTER);
    EXPECT(vst_controller_create_state_feedback(joint, NULL, &ctrl), VST_ERR_NULL_POINTER);
    EXPECT(vst_controller_create_state_feedback(joint, &cc, NULL), VST_ERR_NULL_POINTER);
    EXPECT(vst_controller_create_state_feedback(joint, &cc, &ctrl), VST_OK);
    EXPECT(vst_controller_create_pd(joint, 0.0, -1.0, 50.0, sigma, &pd), VST_ERR_OUT_OF_RANGE);
    EXPECT(vst_controller_create_pd(joint, 0.0, 2000.0, 50.0, sigma, &pd), VST_OK);

    EXPECT(vst_plant_config_default(NULL), VST_ERR_NULL_POINTER);
    EXPECT(vst_plant_config_default(&pc), VST_OK);
    pc.struct_size = sizeof pc + 8;
    EXPECT(vst_plant_create(joint, &pc, &plant), VST_ERR_WRONG_SIZE);
    pc.struct_size = sizeof pc;
    pc.max_rate = nan;
    EXPECT(vst_plant_create(joint, &pc, &plant), VST_ERR_OUT_OF_RANGE);
    pc.max_rate = 1e4;
    /* the integrator and its tolerances (ABI 0.3), checked whatever the integrator */
    pc.integrator = 3;
    EXPECT(vst_plant_create(joint, &pc, &plant), VST_ERR_INVALID_ARGUMENT);
    pc.integrator = VST_INTEGRATOR_ADAPTIVE;
    pc.rtol = nan;
    EXPECT(vst_plant_create(joint, &pc, &plant), VST_ERR_NON_FINITE);
    pc.rtol = 0.0;
    EXPECT(vst_plant_create(joint, &pc, &plant), VST_ERR_OUT_OF_RANGE);
    pc.rtol = 1e-8;
    pc.atol = -1e-9;
    EXPECT(vst_plant_create(joint, &pc, &plant), VST_ERR_OUT_OF_RANGE);
    pc.atol = inf;
    EXPECT(vst_plant_create(joint, &pc, &plant), VST_ERR_NON_FINITE);
    pc.atol = 1e-10;
    {
        VstPlant *adaptive = NULL;
        EXPECT(vst_plant_create(joint, &pc, &adaptive), VST_OK);
        EXPECT(vst_plant_step(adaptive, 1e-4, 200000), VST_ERR_INVALID_ARGUMENT);
        EXPECT(vst_plant_step(adaptive, 1e-4, 10), VST_OK);
        EXPECT(vst_plant_destroy(&adaptive), VST_OK);
        /* a caller built against ABI 0.3 declares its struct's size, 56 bytes (up to
           max_rate): the library reads no further and takes the defaults for the rest */
        pc.struct_size = 56;
        pc.integrator = 99;
        EXPECT(vst_plant_create(joint, &pc, &adaptive), VST_OK);
        EXPECT(vst_plant_destroy(&adaptive), VST_OK);
    }
    EXPECT(vst_plant_config_default(&pc), VST_OK);
    EXPECT(vst_plant_create(joint, &pc, &plant), VST_OK);

    /* control steps: NULLs, NaN and inf in every field */
    m.sigma = sigma;
    EXPECT(vst_controller_step(ctrl, &m, &r, &cmd), VST_OK);
    EXPECT(vst_controller_step(NULL, &m, &r, &cmd), VST_ERR_NULL_POINTER);
    EXPECT(vst_controller_step(ctrl, NULL, &r, &cmd), VST_ERR_NULL_POINTER);
    EXPECT(vst_controller_step(ctrl, &m, NULL, &cmd), VST_ERR_NULL_POINTER);
    EXPECT(vst_controller_step(ctrl, &m, &r, NULL), VST_ERR_NULL_POINTER);
    double *mf = (double *)&m;
    for (size_t i = 0; i < sizeof m / sizeof(double); i++) {
        for (int k = 0; k < 3; k++) {
            VstMeasurement keep = m;
            mf[i] = k == 0 ? nan : (k == 1 ? inf : -inf);
            VstCommand before = cmd;
            expect("vst_controller_step(non-finite measurement)",
                   vst_controller_step(ctrl, &m, &r, &cmd), VST_ERR_NON_FINITE);
            expect("vst_controller_step(non-finite measurement, PD)",
                   vst_controller_step(pd, &m, &r, &cmd), VST_ERR_NON_FINITE);
            if (!same_command(&before, &cmd))
                printf("FAIL: command written on error\n"), failures++;
            m = keep;
        }
    }
    double *rf = (double *)&r;
    for (size_t i = 0; i < sizeof r / sizeof(double); i++) {
        VstReferenceSample keep = r;
        rf[i] = i % 2 ? inf : nan;
        expect("vst_controller_step(non-finite reference)",
               vst_controller_step(ctrl, &m, &r, &cmd), VST_ERR_NON_FINITE);
        r = keep;
    }
    /* extreme but finite measurements: an error code or a finite command, never a crash */
    double extremes[] = {1e300, -1e300, 1e-300, 5.0, -5.0};
    for (size_t i = 1; i < sizeof m / sizeof(double); i++) {
        for (size_t e = 0; e < sizeof extremes / sizeof extremes[0]; e++) {
            VstMeasurement keep = m;
            mf[i] = extremes[e];
            VstStatus s = vst_controller_step(ctrl, &m, &r, &cmd);
            checks++;
            if (s == VST_OK && !(isfinite(cmd.tau_theta) && isfinite(cmd.sigma_d))) {
                printf("FAIL: non-finite command for an extreme measurement\n");
                failures++;
            }
            if (s == VST_ERR_PANIC) printf("FAIL: panic for an extreme measurement\n"), failures++;
            m = keep;
        }
    }
    EXPECT(vst_controller_reset(ctrl), VST_OK);
    EXPECT(vst_controller_reset(NULL), VST_ERR_NULL_POINTER);

    /* plant */
    st = (VstState){0.0, 0.0, sigma, 0.0, 0.0, 0.0};
    EXPECT(vst_plant_set_state(plant, NULL, 0.0), VST_ERR_NULL_POINTER);
    st.dq = nan;
    EXPECT(vst_plant_set_state(plant, &st, 0.0), VST_ERR_NON_FINITE);
    st.dq = 0.0;
    EXPECT(vst_plant_set_state(plant, &st, inf), VST_ERR_NON_FINITE);
    EXPECT(vst_plant_set_state(plant, &st, 0.0), VST_OK);
    EXPECT(vst_controller_step(ctrl, &m, &r, &cmd), VST_OK);
    VstCommand bad = cmd;
    bad.tau_theta = nan;
    EXPECT(vst_plant_apply_command(plant, &bad, 0.0), VST_ERR_NON_FINITE);
    EXPECT(vst_plant_apply_command(plant, &cmd, inf), VST_ERR_NON_FINITE);
    EXPECT(vst_plant_apply_command(plant, NULL, 0.0), VST_ERR_NULL_POINTER);
    EXPECT(vst_plant_apply_command(plant, &cmd, 0.0), VST_OK);
    EXPECT(vst_plant_step(plant, 0.0, 10), VST_ERR_OUT_OF_RANGE);
    EXPECT(vst_plant_step(plant, nan, 10), VST_ERR_OUT_OF_RANGE);
    EXPECT(vst_plant_step(plant, 1e-4, 10), VST_OK);
    EXPECT(vst_plant_log_row(plant, 0.0, &cmd, 0.0, row, n_signals - 1), VST_ERR_WRONG_SIZE);
    EXPECT(vst_plant_log_row(plant, 0.0, &cmd, 0.0, row, n_signals + 1), VST_ERR_WRONG_SIZE);
    EXPECT(vst_plant_log_row(plant, 0.0, &cmd, 0.0, NULL, n_signals), VST_ERR_NULL_POINTER);
    EXPECT(vst_plant_log_row(plant, 0.5, &cmd, 0.25, row, n_signals), VST_OK);
    EXPECT(vst_plant_get_state(plant, &st, NULL), VST_ERR_NULL_POINTER);
    EXPECT(vst_plant_get_state(plant, &st, &t), VST_OK);
    /* the row's columns are the named signals: time, state, reference and command */
    {
        const struct {
            const char *name;
            double value;
        } want[] = {{"t", 0.5},           {"theta", st.theta},      {"q", st.q},
                    {"sigma", st.sigma}, {"phi", st.theta - st.q}, {"dq", st.dq},
                    {"q_d", 0.25},        {"sigma_d", cmd.sigma_d}, {"kp", cmd.gains.kp}};
        size_t found = 0;
        for (size_t c = 0; c < n_signals; c++) {
            const char *name = vst_signal_name(c), *unit = vst_signal_unit(c);
            const char *what = vst_signal_description(c);
            checks++;
            if (name == NULL || unit == NULL || what == NULL || !*name || !*unit || !*what) {
                printf("FAIL: signal %zu has no name, unit or description\n", c);
                failures++;
                continue;
            }
            for (size_t w = 0; w < sizeof want / sizeof want[0]; w++) {
                if (strcmp(name, want[w].name)) continue;
                found++;
                checks++;
                if (row[c] != want[w].value) {
                    printf("FAIL: column %s = %.17g, expected %.17g\n", name, row[c],
                           want[w].value);
                    failures++;
                }
            }
        }
        checks++;
        if (found != sizeof want / sizeof want[0]) printf("FAIL: %zu columns found\n", found), failures++;
        checks++;
        if (vst_signal_name(n_signals) != NULL || vst_signal_unit(n_signals) != NULL ||
            vst_signal_description(n_signals) != NULL)
            printf("FAIL: a signal past the count\n"), failures++;
    }
    /* a huge torque diverges: an error code, the last good state kept */
    cmd.tau_theta = 1e300;
    EXPECT(vst_plant_apply_command(plant, &cmd, 1e300), VST_OK);
    EXPECT(vst_plant_step(plant, 1e-4, 100000), VST_ERR_DIVERGED);
    EXPECT(vst_plant_get_state(plant, &st, &t), VST_OK);
    if (!(isfinite(st.theta) && isfinite(st.q))) printf("FAIL: non-finite kept state\n"), failures++;
    EXPECT(vst_plant_reset(plant), VST_OK);
    uint32_t ns, np;
    EXPECT(vst_sim_timing(1e-3, 3e-4, 1.0, &ns, &np), VST_ERR_INVALID_ARGUMENT);
    EXPECT(vst_sim_timing(1e-3, 1e-4, 1.0, NULL, &np), VST_ERR_NULL_POINTER);
    VstReference ref = {VST_REFERENCE_SMOOTH_STEP, 0.0, 0.5, 0.5, -1.0, 0.0, 0.0};
    EXPECT(vst_reference_sample(&ref, 0.0, &r), VST_ERR_OUT_OF_RANGE);
    ref.kind = 42;
    EXPECT(vst_reference_sample(&ref, 0.0, &r), VST_ERR_INVALID_ARGUMENT);

    /* wrong-type and fake handles: the magic check */
    EXPECT(vst_controller_step((VstController *)plant, &m, &r, &cmd), VST_ERR_INVALID_HANDLE);
    EXPECT(vst_plant_step((VstPlant *)ctrl, 1e-4, 1), VST_ERR_INVALID_HANDLE);
    EXPECT(vst_joint_sigma_from_fraction((VstJoint *)ctrl, 0.5, &sigma), VST_ERR_INVALID_HANDLE);
    uint64_t fake[64];
    memset(fake, 0, sizeof fake);
    EXPECT(vst_controller_step((VstController *)fake, &m, &r, &cmd), VST_ERR_INVALID_HANDLE);
    EXPECT(vst_controller_step((VstController *)((char *)fake + 1), &m, &r, &cmd),
           VST_ERR_INVALID_HANDLE);
    VstController *fake_ptr = (VstController *)fake;
    EXPECT(vst_controller_destroy(&fake_ptr), VST_ERR_INVALID_HANDLE);

    /* destroyed handles: destroy sets the caller's pointer to NULL */
    EXPECT(vst_controller_destroy(NULL), VST_ERR_NULL_POINTER);
    EXPECT(vst_controller_destroy(&ctrl), VST_OK);
    if (ctrl != NULL) printf("FAIL: destroy left the pointer\n"), failures++;
    EXPECT(vst_controller_step(ctrl, &m, &r, &cmd), VST_ERR_NULL_POINTER);
    EXPECT(vst_controller_reset(ctrl), VST_ERR_NULL_POINTER);
    EXPECT(vst_controller_destroy(&ctrl), VST_OK); /* double destroy: a no-op */
    EXPECT(vst_plant_destroy(&plant), VST_OK);
    EXPECT(vst_plant_step(plant, 1e-4, 1), VST_ERR_NULL_POINTER);
    EXPECT(vst_plant_destroy(&plant), VST_OK);
    /* a controller outlives the joint it was made from (it holds a copy) */
    EXPECT(vst_joint_destroy(&joint), VST_OK);
    EXPECT(vst_controller_step(pd, &m, &r, &cmd), VST_OK);
    EXPECT(vst_joint_sigma_from_fraction(joint, 0.5, &sigma), VST_ERR_NULL_POINTER);
    EXPECT(vst_controller_destroy(&pd), VST_OK);
    EXPECT(vst_joint_destroy(&joint2), VST_OK);
    EXPECT(vst_joint_destroy(&joint), VST_OK);

    /* messages: truncation and the length query */
    vst_joint_create_builtin("no_such_joint", &joint);
    char small[8];
    size_t full = vst_last_error_message(NULL, 0);
    size_t n = vst_last_error_message(small, sizeof small);
    checks++;
    if (!(full > sizeof small && n == full && strlen(small) == sizeof small - 1)) {
        printf("FAIL: message truncation (full %zu, returned %zu, copied %zu)\n", full, n,
               strlen(small));
        failures++;
    }
    checks++;
    if (strcmp(vst_status_name(12345), "unknown") != 0) printf("FAIL: status name\n"), failures++;

    free(row);
    printf("%d checks, %d failures\n", checks, failures);
    return failures ? 1 : 0;
}
