/*
 * The paper's scheduled state-feedback controller against the plant, both through the
 * varistiff C ABI, in the loop `varistiff simulate` runs: at each control instant
 * k * control_dt the plant is measured, the controller steps, the command is applied
 * (zero-order hold) and the row of trajectory.csv (its columns) is written to stdout; then the plant
 * integrates one control period (RK4 physics steps, or the integrator chosen).
 *
 * usage: closed_loop --joint NAME [--preset P] [--duration S] [--amplitude RAD]
 *                    [--control-rate HZ] [--physics-rate HZ] [--model reduced|full]
 *                    [--design paper|robust] (default: the ABI's, the CLI's: robust)
 *                    [--budget N]   (N scheduler evaluations per step; 0 = unbounded, the
 *                                    CLI's optimiser and this example's default; -1 = the
 *                                    ABI's default, the bounded budget of a real-time loop)
 *                    [--integrator rk4|semi-implicit|adaptive] [--rtol R] [--atol A]
 *                                   (default: the ABI's, the CLI's: RK4; the adaptive
 *                                    Dormand-Prince pair at the tolerances R, A, default the
 *                                    ABI's: one vst_plant_step per control period)
 */
#include "varistiff.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fail(const char *what, VstStatus s) {
    char msg[VST_ERROR_MESSAGE_CAPACITY];
    vst_last_error_message(msg, sizeof msg);
    fprintf(stderr, "closed_loop: %s: %s: %s\n", what, vst_status_name((int32_t)s), msg);
    return 2;
}

#define CHECK(call)                                                                        \
    do {                                                                                   \
        VstStatus st_ = (call);                                                            \
        if (st_ != VST_OK) {                                                               \
            rc = fail(#call, st_);                                                         \
            goto done;                                                                     \
        }                                                                                  \
    } while (0)

/* The columns of trajectory.csv are every logged signal, in the core's order
 * (vst_signal_name; python/varistiff/results/joint.py COLUMNS reads the same list).
 * tests/test_ffi_examples.py checks the header. */

int main(int argc, char **argv) {
    const char *joint_name = NULL;
    const char *model = NULL; /* NULL: the core's default model, as varistiff simulate's */
    double preset = 1.0, duration = 3.0, amplitude = 0.5;
    double control_rate = 0.0, physics_rate = 0.0; /* 0: the core's (vst_sim_defaults) */
    long budget = 0; /* the CLI's (unbounded) optimiser, so that the runs are the same */
    const char *design = NULL; /* NULL: the ABI's default, the CLI's (robust) */
    const char *integrator = NULL; /* NULL: the ABI's default, the CLI's (RK4) */
    const char *rtol_arg = NULL, *atol_arg = NULL; /* NULL: the ABI's defaults */
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        if (v == NULL) {
            fprintf(stderr, "closed_loop: %s needs a value\n", a);
            return 2;
        }
        if (!strcmp(a, "--joint")) joint_name = v;
        else if (!strcmp(a, "--preset")) preset = atof(v);
        else if (!strcmp(a, "--duration")) duration = atof(v);
        else if (!strcmp(a, "--amplitude")) amplitude = atof(v);
        else if (!strcmp(a, "--control-rate")) control_rate = atof(v);
        else if (!strcmp(a, "--physics-rate")) physics_rate = atof(v);
        else if (!strcmp(a, "--model")) model = v;
        else if (!strcmp(a, "--budget")) budget = atol(v);
        else if (!strcmp(a, "--design")) design = v;
        else if (!strcmp(a, "--integrator")) integrator = v;
        else if (!strcmp(a, "--rtol")) rtol_arg = v;
        else if (!strcmp(a, "--atol")) atol_arg = v;
        else {
            fprintf(stderr, "closed_loop: unknown option %s\n", a);
            return 2;
        }
        i++;
    }
    if (joint_name == NULL) {
        fprintf(stderr, "closed_loop: --joint is required\n");
        return 2;
    }
    if (vst_abi_version() / 10000 != VST_ABI_VERSION_MAJOR) {
        fprintf(stderr, "closed_loop: library ABI %u, header %d\n", vst_abi_version(),
                VST_ABI_VERSION);
        return 2;
    }

    int rc = 0;
    VstJoint *joint = NULL;
    VstController *ctrl = NULL;
    VstPlant *plant = NULL;
    /* one logged row: vst_signal_count() doubles (the core's signal table) */
    const size_t n_signals = vst_signal_count();
    double *row = malloc(n_signals * sizeof *row);
    if (row == NULL) return 1;

    CHECK(vst_joint_create_builtin(joint_name, &joint));
    /* the CLI's preset -> sigma mapping and its default controller */
    double sigma;
    CHECK(vst_joint_sigma_from_fraction(joint, preset, &sigma));
    VstControllerConfig cc;
    if (design == NULL) {
        CHECK(vst_controller_config_default(joint, &cc));
    } else if (!strcmp(design, "paper") || !strcmp(design, "robust")) {
        VstDesign d = strcmp(design, "paper") ? VST_DESIGN_ROBUST : VST_DESIGN_PAPER;
        CHECK(vst_controller_config_design(joint, (uint32_t)d, &cc));
    } else {
        fprintf(stderr, "closed_loop: --design %s is not paper or robust\n", design);
        rc = 2;
        goto done;
    }
    cc.sigma = sigma;
    if (budget >= 0) cc.eval_budget = (uint32_t)budget;
    CHECK(vst_controller_create_state_feedback(joint, &cc, &ctrl));

    VstPlantConfig pc;
    CHECK(vst_plant_config_default(&pc));
    if (model) pc.model = strcmp(model, "full") ? VST_MODEL_REDUCED : VST_MODEL_FULL;
    if (integrator != NULL) {
        if (!strcmp(integrator, "rk4")) pc.integrator = VST_INTEGRATOR_RK4;
        else if (!strcmp(integrator, "semi-implicit"))
            pc.integrator = VST_INTEGRATOR_SEMI_IMPLICIT_EULER;
        else if (!strcmp(integrator, "adaptive")) pc.integrator = VST_INTEGRATOR_ADAPTIVE;
        else {
            fprintf(stderr, "closed_loop: --integrator %s is not rk4, semi-implicit or adaptive\n",
                    integrator);
            rc = 2;
            goto done;
        }
    }
    /* the tolerances are checked by vst_plant_create (a typed error naming them) */
    if (rtol_arg != NULL) pc.rtol = atof(rtol_arg);
    if (atol_arg != NULL) pc.atol = atof(atol_arg);
    CHECK(vst_plant_create(joint, &pc, &plant));
    /* the CLI's initial state: at rest at theta = q = 0 with the preset */
    VstState s0 = {0.0, 0.0, sigma, 0.0, 0.0, 0.0};
    CHECK(vst_plant_set_state(plant, &s0, 0.0));

    /* the CLI's --reference step: the core's default step, 0 -> amplitude */
    VstReference ref;
    CHECK(vst_reference_default(VST_REFERENCE_SMOOTH_STEP, &ref));
    ref.q1 = amplitude;
    double control_dt, physics_dt; /* the core's rates unless given */
    CHECK(vst_sim_defaults(&control_dt, &physics_dt));
    if (control_rate != 0.0) control_dt = 1.0 / control_rate;
    if (physics_rate != 0.0) physics_dt = 1.0 / physics_rate;
    uint32_t n_sub, n_periods;
    CHECK(vst_sim_timing(control_dt, physics_dt, duration, &n_sub, &n_periods));

    for (size_t c = 0; c < n_signals; c++) printf("%s%s", c ? "," : "", vst_signal_name(c));
    printf("\n");
    for (uint32_t k = 0; k <= n_periods; k++) {
        double t = (double)k * control_dt;
        VstReferenceSample r;
        VstMeasurement m;
        VstCommand cmd;
        CHECK(vst_reference_sample(&ref, t, &r));
        CHECK(vst_plant_measure(plant, t, &m));
        CHECK(vst_controller_step(ctrl, &m, &r, &cmd));
        CHECK(vst_plant_apply_command(plant, &cmd, 0.0));
        CHECK(vst_plant_log_row(plant, t, &cmd, r.q, row, n_signals));
        for (size_t c = 0; c < n_signals; c++) printf("%s%.17g", c ? "," : "", row[c]);
        printf("\n");
        if (k == n_periods) break;
        CHECK(vst_plant_step(plant, physics_dt, n_sub));
    }

done:
    free(row);
    vst_plant_destroy(&plant);
    vst_controller_destroy(&ctrl);
    vst_joint_destroy(&joint);
    return rc;
}
