/*
 * varistiff.vsa: a MuJoCo actuator plugin (mjPLUGIN_ACTUATOR) that drives MuJoCo joints
 * through variable stiffness actuators of the varistiff C ABI (include/varistiff.h).
 *
 * Per actuator the motor side lives in MuJoCo's actuator state (actdim = 2), integrated by
 * MuJoCo's own integrator together with the links (RK4: one ODE). Reduced model (6)-(7):
 *   act = [phi, dtheta],  phi = theta - q (0: a relaxed spring wherever the link starts),
 *   dphi/dt = dtheta - dq,   J_theta ddtheta = f_theta,   link torque f_q,
 * f_theta and f_q from vst_plant_transmission (end stop and losses as varistiff's). Full
 * model (4), model="full": act = [phi, p_theta] with the motor's momentum
 * p_theta = (J_theta + J_phi) dtheta - J_phi dq, whose rate f_theta + c needs no link
 * acceleration (vst_plant_momentum_form); the link carries the armature
 * a = J_phi J_theta / (J_theta + J_phi) (the joint's MJCF armature; the difference of a(phi)
 * from it is applied explicitly on the last qacc) and the force f_q + c + J_phi (f_theta -
 * c) / (J_theta + J_phi). The controller runs every n_sub physics steps with its command
 * held (zero-order hold), as `varistiff simulate` runs it; the adjuster is ideal (sigma
 * jumps to sigma_d). Attributes and caveats: docs/mujoco.md.
 * SPDX-License-Identifier: MIT OR Apache-2.0
 */

#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <mujoco/mujoco.h>

#include "varistiff.h"

#define VSP_NAME "varistiff.vsa"
#define VSP_MAX_JOINTS 64
#define VSP_PATH_MAX 4096

/* plugin_state layout: [control index k, physics steps since the last control instant,
   command pending (1: run the controller at the next evaluation), tau_theta[n], sigma[n],
   V[n], r[n], r_filtered[n], threshold_auto[n], detected, t_detect, joint, sign,
   r_detect, q_retract[n]]: the held command, each spring's potential (end stop included, J) at the last
   evaluation (after mj_forward: at the current state), and the collision observer's
   block (zero without one; docs/safety.md): its residual r and band-passed residual at
   the last control instant (N m), the automatic threshold of the run so far (N m, the
   core's rule: a collision-free run calibrates it), the first detection (detected 1,
   its time (s), joint (0-based), sign and residual (N m)) and the held reference of the
   retract reaction (rad). */
enum { ST_K = 0, ST_SUB = 1, ST_PENDING = 2, ST_HEAD = 3 };
/* The observer block's offsets for n actuators. */
#define ST_R(n) (ST_HEAD + 3 * (n))
#define ST_RF(n) (ST_HEAD + 4 * (n))
#define ST_AUTO(n) (ST_HEAD + 5 * (n))
#define ST_DET(n) (ST_HEAD + 6 * (n))
#define ST_DET_LEN 5
#define ST_RETRACT(n) (ST_DET(n) + ST_DET_LEN)

enum Reaction { REACT_NONE, REACT_STIFFNESS, REACT_FLOAT, REACT_RETRACT };

enum Controller { CTRL_NONE, CTRL_PD, CTRL_STATE_FEEDBACK, CTRL_MODAL };
enum Dynamics { DYN_ROBOT, DYN_MUJOCO };

/* The virtual time step of the controllers' central differences of tau_d along the
   reference (s): the core's (control/robot/state_feedback.rs), so that dynamics="mujoco" takes
   the derivatives the controller would form itself. */
#define VSP_TAU_EPS 1e-4
/* The step of the fourth-order central differences of g(q) that give dg/dq (rad). */
#define VSP_GRAVITY_STEP 1e-3

/* Set while this thread builds a plugin's scratch mjData: mj_makeData then calls this
   plugin's init again for the scratch, which must not build (and recurse). */
static _Thread_local int g_scratch = 0;
enum RefKind { REF_CTRL, REF_STEP, REF_HOLD };

static const char* const kAttributes[] = {
    "joint", "preset", "sigma", "model", "controller", "design", "robot",
    "control_rate", "reference", "q0", "q1", "t0", "move_duration", "sampling_aware",
    "dynamics", "element_spec", "inertias", "tau_theta_max",
    "observer_gain", "observer_threshold", "observer_band", "reaction", "retract_distance",
};
#define N_ATTRIBUTES ((int)(sizeof(kAttributes) / sizeof(kAttributes[0])))

typedef struct Vsp {
  int n;
  int act_id[VSP_MAX_JOINTS];   /* actuator ids, in the robot's joint order */
  int qadr[VSP_MAX_JOINTS];     /* the driven joints' qpos and qvel addresses */
  int vadr[VSP_MAX_JOINTS];
  VstJoint* joints[VSP_MAX_JOINTS];
  VstPlant* plants[VSP_MAX_JOINTS]; /* each transmission, of the model below */
  int full;                         /* model="full": act[1] is the motor momentum */
  double armature[VSP_MAX_JOINTS];  /* the driven joints' MJCF armature (model="full") */
  VstRobot* robot;
  VstRobotController* ctrl;
  int controller;
  /* the collision observer (observer_gain given), its reaction, the softest presets
     (reaction "stiffness"), the last control index it stepped on (-1: none yet) */
  VstObserver* obs;
  int reaction;
  double retract_distance;
  double softest[VSP_MAX_JOINTS];
  double obs_k;
  double residual[VSP_MAX_JOINTS], obs_gravity[VSP_MAX_JOINTS];
  double sigma0[VSP_MAX_JOINTS];
  /* each joint's sigma range, read once at init: the ideal adjuster's clamp of every
     control step */
  double sigma_lo[VSP_MAX_JOINTS], sigma_hi[VSP_MAX_JOINTS];
  double control_dt;
  uint32_t n_sub;
  int ref_kind;
  VstReference ref[VSP_MAX_JOINTS];
  /* scratch of one evaluation */
  double force[VSP_MAX_JOINTS];
  double theta[VSP_MAX_JOINTS], dtheta[VSP_MAX_JOINTS], q[VSP_MAX_JOINTS];
  double dq[VSP_MAX_JOINTS], sigma[VSP_MAX_JOINTS];
  double tau_cmd[VSP_MAX_JOINTS], sigma_cmd[VSP_MAX_JOINTS];
  VstReferenceSample samples[VSP_MAX_JOINTS];
  int warned;
  /* dynamics="mujoco": the rigid-body terms from MuJoCo (mj_fullM, mj_rne on a scratch
     mjData at the reference) instead of the robot's URDF model */
  int dynamics;
  mjData* scratch;
  mjtNum* full_m;  /* nv x nv */
  mjtNum* rne_out; /* nv */
  double mass[VSP_MAX_JOINTS * VSP_MAX_JOINTS], jac[VSP_MAX_JOINTS * VSP_MAX_JOINTS];
  double grav[VSP_MAX_JOINTS], tau3[3][VSP_MAX_JOINTS], dtau[VSP_MAX_JOINTS];
  double ddtau[VSP_MAX_JOINTS], gp[VSP_MAX_JOINTS], gm[VSP_MAX_JOINTS];
  double qs[VSP_MAX_JOINTS], vs[VSP_MAX_JOINTS], as[VSP_MAX_JOINTS];
} Vsp;

/* ---------------------------------------------------------------- configuration -- */

/* The attribute's text, NULL when absent or empty. */
static const char* attr(const mjModel* m, int instance, const char* name) {
  const char* v = mj_getPluginConfig(m, instance, name);
  return (v && v[0]) ? v : NULL;
}

/* Splits `text` at spaces or commas into at most `cap` tokens of `buf` (NUL-separated). */
static int split(const char* text, char* buf, size_t len, const char** tok, int cap) {
  size_t i = 0;
  int k = 0;
  snprintf(buf, len, "%s", text);
  while (buf[i]) {
    while (buf[i] == ' ' || buf[i] == ',' || buf[i] == '\t' || buf[i] == '\n') buf[i++] = 0;
    if (!buf[i]) break;
    if (k == cap) return cap + 1;
    tok[k++] = buf + i;
    while (buf[i] && buf[i] != ' ' && buf[i] != ',' && buf[i] != '\t' && buf[i] != '\n') i++;
  }
  return k;
}

/* The most values one attribute holds: 6 per actuator (inertias). */
#define VSP_MAX_VALUES (6 * VSP_MAX_JOINTS)

/* Reads `per` numbers for every one of n actuators of attribute `name`: `per` values
   (applied to every actuator) or `per * n` (actuator by actuator); `fallback` for all when
   absent. Infinite values only with `allow_inf` (positive infinity: "inf"). Returns 0 on
   success, -1 after a warning naming the attribute. */
static int read_values(const mjModel* m, int instance, const char* name, int n, int per,
                       double fallback, int allow_inf, double* out) {
  const char* text = attr(m, instance, name);
  const char* tok[VSP_MAX_VALUES + 1];
  if (!text) {
    for (int i = 0; i < per * n; i++) out[i] = fallback;
    return 0;
  }
  size_t len = strlen(text) + 1;
  char* buf = (char*)malloc(len);
  if (!buf) {
    mju_warning("%s: attribute '%s': out of memory", VSP_NAME, name);
    return -1;
  }
  int k = split(text, buf, len, tok, VSP_MAX_VALUES);
  int rc = 0;
  if (k != per && k != per * n) {
    if (per == 1) {
      mju_warning("%s: attribute '%s' = '%s' needs 1 or %d values (one per actuator)",
                  VSP_NAME, name, text, n);
    } else {
      mju_warning("%s: attribute '%s' = '%s' needs %d or %d values (%d per actuator)",
                  VSP_NAME, name, text, per, per * n, per);
    }
    rc = -1;
  }
  for (int i = 0; rc == 0 && i < k; i++) {
    char* end = NULL;
    double v = strtod(tok[i], &end);
    int ok = end != tok[i] && !*end && (isfinite(v) || (allow_inf && v > 0.0));
    if (!ok) {
      mju_warning("%s: attribute '%s' = '%s' is not a (finite) number", VSP_NAME, name,
                  tok[i]);
      rc = -1;
      break;
    }
    out[i] = v;
  }
  for (int i = k; rc == 0 && i < per * n; i++) out[i] = out[i % per];
  free(buf);
  return rc;
}

/* Reads one number or n numbers (a single value applies to every joint) of attribute
   `name`; `fallback` when absent. Returns 0 on success, -1 after a warning naming it. */
static int read_numbers(const mjModel* m, int instance, const char* name, int n,
                        double fallback, double* out) {
  return read_values(m, instance, name, n, 1, fallback, 0, out);
}

/* The index of `text` in `names` (NULL-terminated), or -1 after a warning naming `name`. */
static int read_choice(const mjModel* m, int instance, const char* name, const char* fallback,
                       const char* const* names) {
  const char* text = attr(m, instance, name);
  if (!text) text = fallback;
  for (int i = 0; names[i]; i++) {
    if (strcmp(text, names[i]) == 0) return i;
  }
  char valid[256] = "";
  for (int i = 0; names[i]; i++) {
    strncat(valid, i ? ", " : "", sizeof valid - strlen(valid) - 1);
    strncat(valid, names[i], sizeof valid - strlen(valid) - 1);
  }
  mju_warning("%s: attribute '%s' = '%s' is unknown: valid are %s", VSP_NAME, name, text,
              valid);
  return -1;
}

/* A warning naming the attribute and the C ABI's last error; returns -1. */
static int vst_fail(const char* name, const char* text, VstStatus s) {
  char msg[VST_ERROR_MESSAGE_CAPACITY];
  vst_last_error_message(msg, sizeof msg);
  mju_warning("%s: attribute '%s' = '%s': %s (%s)", VSP_NAME, name, text, msg,
              vst_status_name((int32_t)s));
  return -1;
}

/* The directory of this shared library (for the built-in robots shipped beside it). */
static const char kAnchor = 0; /* an address inside this library, for dladdr */

static void own_dir(char* buf, size_t len) {
  Dl_info info;
  buf[0] = 0;
  if (dladdr(&kAnchor, &info) && info.dli_fname) {
    snprintf(buf, len, "%s", info.dli_fname);
    char* slash = strrchr(buf, '/');
    if (slash) *slash = 0; else buf[0] = 0;
  }
}

/* `robot`: a URDF path, or a built-in name (robots shipped in the wheel, ../data/robots). */
static void robot_path(const char* text, char* buf, size_t len) {
  if (strchr(text, '/') || strstr(text, ".urdf")) {
    snprintf(buf, len, "%s", text);
    return;
  }
  char dir[VSP_PATH_MAX];
  own_dir(dir, sizeof dir);
  int r = snprintf(buf, len, "%s/../data/robots/%s.urdf", dir, text);
  if (r < 0 || (size_t)r >= len) snprintf(buf, len, "%s", text); /* too long: as given */
}

/* The actuators of this instance, in actuator order. */
static int count_actuators(const mjModel* m, int instance) {
  int n = 0;
  for (int i = 0; i < m->nu; i++) n += m->actuator_plugin[i] == instance;
  return n;
}

static void vsp_free(Vsp* v) {
  if (!v) return;
  for (int i = 0; i < v->n; i++) {
    vst_plant_destroy(&v->plants[i]);
    vst_joint_destroy(&v->joints[i]);
  }
  vst_robot_controller_destroy(&v->ctrl);
  vst_observer_destroy(&v->obs);
  vst_robot_destroy(&v->robot);
  if (v->scratch) mj_deleteData(v->scratch);
  free(v->full_m);
  free(v->rne_out);
  free(v);
}

static int read_actuators(const mjModel* m, int instance, Vsp* v) {
  int k = 0;
  for (int i = 0; i < m->nu; i++) {
    if (m->actuator_plugin[i] != instance) continue;
    if (k == VSP_MAX_JOINTS) {
      mju_warning("%s: more than %d actuators in one instance", VSP_NAME, VSP_MAX_JOINTS);
      return -1;
    }
    const char* name = mj_id2name(m, mjOBJ_ACTUATOR, i);
    name = name ? name : "(unnamed)";
    if (m->actuator_trntype[i] != mjTRN_JOINT) {
      mju_warning("%s: actuator %d '%s': attribute 'joint' must name a hinge joint (the "
                  "transmission must be a joint)", VSP_NAME, i, name);
      return -1;
    }
    int j = m->actuator_trnid[2 * i];
    if (j < 0 || m->jnt_type[j] != mjJNT_HINGE) {
      mju_warning("%s: actuator %d '%s': attribute 'joint' must name a hinge joint",
                  VSP_NAME, i, name);
      return -1;
    }
    if (m->actuator_actnum[i] != 2) {
      mju_warning("%s: actuator %d '%s': attribute 'actdim' = %d, must be 2 (act = [phi, "
                  "dtheta]): add actdim=\"2\" to the actuator's plugin element",
                  VSP_NAME, i, name, m->actuator_actnum[i]);
      return -1;
    }
    const mjtNum* gear = m->actuator_gear + 6 * i;
    if (gear[0] != 1.0) {
      mju_warning("%s: actuator %d '%s': attribute 'gear' = %g, must be 1 (the joint's gear "
                  "ratio belongs to the varistiff joint)", VSP_NAME, i, name, gear[0]);
      return -1;
    }
    if (m->actuator_dyntype[i] != mjDYN_NONE) {
      mju_warning("%s: actuator %d '%s': attribute 'dyntype' must be none", VSP_NAME, i, name);
      return -1;
    }
    v->act_id[k] = i;
    v->qadr[k] = m->jnt_qposadr[j];
    v->vadr[k] = m->jnt_dofadr[j];
    k++;
  }
  v->n = k;
  if (k == 0) {
    mju_warning("%s: instance %d drives no actuator", VSP_NAME, instance);
    return -1;
  }
  return 0;
}

/* Attribute 'element_spec' (e.g. a joint file resolved by varistiff mujoco export): each
   actuator's element as the TOML text of a joint file's
   [element] table (docs/elements.md: any kind of the core, cam profiles polynomial and
   spline included), one for all or one per actuator separated by ';' (TOML has no ';'
   outside strings); with 'inertias' (6 per actuator) and 'tau_theta_max'. */
static int read_joint_specs(const mjModel* m, int instance, Vsp* v) {
  const char* text = attr(m, instance, "element_spec");
  if (!attr(m, instance, "inertias")) {
    mju_warning("%s: attribute 'inertias' is missing: attribute 'element_spec' needs inertias "
                "(J_theta J_q J_c J_r J_sigma gear_ratio, or 6 per actuator)", VSP_NAME);
    return -1;
  }
  double inertias[VSP_MAX_VALUES], tau_max[VSP_MAX_JOINTS];
  if (read_values(m, instance, "inertias", v->n, 6, 0.0, 0, inertias) ||
      read_values(m, instance, "tau_theta_max", v->n, 1, INFINITY, 1, tau_max)) {
    return -1;
  }
  size_t len = strlen(text) + 1;
  char* buf = (char*)malloc(len);
  if (!buf) {
    mju_warning("%s: attribute 'element_spec': out of memory", VSP_NAME);
    return -1;
  }
  memcpy(buf, text, len);
  const char* spec[VSP_MAX_JOINTS];
  int k = 0;
  for (char* part = buf; part && k <= v->n; k++) {
    char* next = strchr(part, ';');
    if (next) *next++ = 0;
    if (k < v->n) spec[k] = part;
    part = next;
  }
  int rc = 0;
  if (k != 1 && k != v->n) {
    mju_warning("%s: attribute 'element_spec' holds %d specs: give 1 or %d (one per actuator, "
                "separated by ';')", VSP_NAME, k, v->n);
    rc = -1;
  }
  for (int i = 0; rc == 0 && i < v->n; i++) {
    const double* in = inertias + 6 * i;
    VstInertias inr = {in[0], in[1], in[2], in[3], in[4], in[5]};
    VstStatus s = vst_joint_create_from_spec(spec[k == 1 ? 0 : i], &inr, tau_max[i],
                                             &v->joints[i]);
    if (s != VST_OK) {
      char what[64];
      snprintf(what, sizeof what, "(actuator %d)", i);
      rc = vst_fail("element_spec", what, s);
    }
  }
  free(buf);
  return rc;
}

static int read_joints(const mjModel* m, int instance, Vsp* v) {
  const char* text = attr(m, instance, "joint");
  static const char* const models[] = {"reduced", "full", NULL};
  v->full = read_choice(m, instance, "model", "reduced", models);
  if (v->full < 0) return -1;
  VstPlantConfig pc;
  vst_plant_config_default(&pc);
  pc.model = v->full ? VST_MODEL_FULL : VST_MODEL_REDUCED;
  for (int i = 0; i < v->n; i++) v->armature[i] = m->dof_armature[v->vadr[i]];
  if (attr(m, instance, "element_spec")) {
    if (text) {
      mju_warning("%s: attributes 'element_spec' and 'joint' exclude each other (a joint "
                  "from its element spec or a built-in one)", VSP_NAME);
      return -1;
    }
    if (read_joint_specs(m, instance, v)) return -1;
  } else {
    if (!text) text = "vs_joint";
    char buf[1024];
    const char* tok[VSP_MAX_JOINTS + 1];
    int k = split(text, buf, sizeof buf, tok, VSP_MAX_JOINTS);
    if (k != 1 && k != v->n) {
      mju_warning("%s: attribute 'joint' = '%s' needs 1 or %d names (one per actuator)",
                  VSP_NAME, text, v->n);
      return -1;
    }
    for (int i = 0; i < v->n; i++) {
      const char* name = tok[k == 1 ? 0 : i];
      size_t len = strlen(name);
      if (strchr(name, '/') || (len > 5 && strcmp(name + len - 5, ".toml") == 0)) {
        mju_warning("%s: attribute 'joint' = '%s': the plugin takes built-in joint names; "
                    "a joint file is resolved into the attributes element_spec, "
                    "inertias and tau_theta_max by `varistiff mujoco export --joints FILE` "
                    "(or varistiff.mujoco.joint_config)", VSP_NAME, name);
        return -1;
      }
      VstStatus s = vst_joint_create_builtin(name, &v->joints[i]);
      if (s != VST_OK) return vst_fail("joint", name, s);
    }
  }
  for (int i = 0; i < v->n; i++) {
    VstStatus s = vst_plant_create(v->joints[i], &pc, &v->plants[i]);
    if (s != VST_OK) return vst_fail("joint", "(plant)", s);
  }
  return 0;
}

static int read_sigma(const mjModel* m, int instance, Vsp* v) {
  double x[VSP_MAX_JOINTS];
  for (int i = 0; i < v->n; i++) {
    double stiff;
    VstStatus s = vst_joint_sigma_range(v->joints[i], &v->sigma_lo[i], &v->sigma_hi[i], &stiff);
    if (s != VST_OK) return vst_fail("joint", "(sigma range)", s);
  }
  const char* sig = attr(m, instance, "sigma");
  if (sig && attr(m, instance, "preset")) {
    mju_warning("%s: attributes 'preset' and 'sigma' exclude each other", VSP_NAME);
    return -1;
  }
  if (sig) {
    if (read_numbers(m, instance, "sigma", v->n, 0.0, x)) return -1;
    for (int i = 0; i < v->n; i++) {
      double lo = v->sigma_lo[i], hi = v->sigma_hi[i];
      if (!(x[i] >= lo && x[i] <= hi)) {
        mju_warning("%s: attribute 'sigma' = %g (actuator %d) is outside the joint's range "
                    "[%g, %g]", VSP_NAME, x[i], i, lo, hi);
        return -1;
      }
      v->sigma0[i] = x[i];
    }
    return 0;
  }
  if (read_numbers(m, instance, "preset", v->n, 1.0, x)) return -1;
  for (int i = 0; i < v->n; i++) {
    if (!(x[i] >= 0.0 && x[i] <= 1.0)) {
      mju_warning("%s: attribute 'preset' = %g (actuator %d) is out of range: valid is "
                  "[0, 1] (1 = stiffest)", VSP_NAME, x[i], i);
      return -1;
    }
    VstStatus s = vst_joint_sigma_from_fraction(v->joints[i], x[i], &v->sigma0[i]);
    if (s != VST_OK) return vst_fail("preset", attr(m, instance, "preset"), s);
  }
  return 0;
}

static int read_timing(const mjModel* m, int instance, Vsp* v) {
  double rate;
  if (read_numbers(m, instance, "control_rate", 1, 1000.0, &rate)) return -1;
  if (!(rate > 0.0)) {
    mju_warning("%s: attribute 'control_rate' = %g must be > 0 (Hz)", VSP_NAME, rate);
    return -1;
  }
  uint32_t periods;
  v->control_dt = 1.0 / rate;
  VstStatus s = vst_sim_timing(v->control_dt, m->opt.timestep, 0.0, &v->n_sub, &periods);
  if (s != VST_OK) {
    char text[64];
    snprintf(text, sizeof text, "%g (timestep %g s)", rate, m->opt.timestep);
    return vst_fail("control_rate", text, s);
  }
  return 0;
}

static int read_reference(const mjModel* m, int instance, Vsp* v) {
  static const char* const kinds[] = {"ctrl", "step", "hold", NULL};
  v->ref_kind = read_choice(m, instance, "reference", "ctrl", kinds);
  if (v->ref_kind < 0) return -1;
  double q0[VSP_MAX_JOINTS], q1[VSP_MAX_JOINTS], t0, move;
  if (read_numbers(m, instance, "q0", v->n, 0.0, q0)) return -1;
  if (read_numbers(m, instance, "q1", v->n, 0.0, q1)) return -1;
  if (read_numbers(m, instance, "t0", 1, 0.5, &t0)) return -1;
  if (read_numbers(m, instance, "move_duration", 1, 0.5, &move)) return -1;
  if (v->ref_kind == REF_STEP && !attr(m, instance, "q1")) {
    mju_warning("%s: attribute 'q1' is missing: reference 'step' needs the target (rad)",
                VSP_NAME);
    return -1;
  }
  for (int i = 0; i < v->n; i++) {
    VstReference r = {0};
    r.kind = v->ref_kind == REF_STEP ? VST_REFERENCE_SMOOTH_STEP : VST_REFERENCE_HOLD;
    r.q0 = q0[i];
    r.q1 = q1[i];
    r.t0 = t0;
    r.duration = move;
    VstReferenceSample probe;
    VstStatus s = vst_reference_sample(&r, 0.0, &probe);
    if (s != VST_OK) return vst_fail("move_duration", attr(m, instance, "move_duration"), s);
    v->ref[i] = r;
  }
  return 0;
}

/* dynamics="mujoco": the scratch mjData the reference's terms are evaluated on, and the
   buffers of mj_fullM and mj_rne. */
static int make_scratch(const mjModel* m, Vsp* v) {
  g_scratch = 1;
  v->scratch = mj_makeData(m);
  g_scratch = 0;
  size_t nv = m->nv > 0 ? (size_t)m->nv : 1;
  v->full_m = (mjtNum*)malloc(nv * nv * sizeof(mjtNum));
  v->rne_out = (mjtNum*)malloc(nv * sizeof(mjtNum));
  if (!v->scratch || !v->full_m || !v->rne_out) {
    mju_warning("%s: attribute 'dynamics' = 'mujoco': out of memory for its scratch data",
                VSP_NAME);
    return -1;
  }
  return 0;
}

/* The robot's link model (attribute 'robot'), once: `who` (the controller or the
   observer) needs it. Returns 0, or -1 after a warning naming the attribute. */
static int make_robot(const mjModel* m, int instance, Vsp* v, const char* who) {
  if (v->robot) return 0;
  const char* robot = attr(m, instance, "robot");
  if (!robot) {
    mju_warning("%s: attribute 'robot' is missing: %s needs the robot's URDF (a path or a "
                "built-in name) for its link model", VSP_NAME, who);
    return -1;
  }
  char path[VSP_PATH_MAX];
  robot_path(robot, path, sizeof path);
  size_t dof = 0;
  VstStatus s = vst_urdf_dof(path, &dof);
  if (s != VST_OK) return vst_fail("robot", robot, s);
  if ((int)dof != v->n) {
    mju_warning("%s: attribute 'robot' = '%s' has %zu joints, the instance drives %d "
                "actuators (one per robot joint, in its order)", VSP_NAME, robot, dof, v->n);
    return -1;
  }
  s = vst_robot_create(path, (const VstJoint* const*)v->joints, (size_t)v->n,
                       v->full ? VST_MODEL_FULL : VST_MODEL_REDUCED, &v->robot);
  if (s != VST_OK) return vst_fail("robot", robot, s);
  return 0;
}

static int read_controller(const mjModel* m, int instance, Vsp* v) {
  static const char* const ctrls[] = {"none", "pd", "state-feedback", "modal", NULL};
  static const char* const designs[] = {"paper", "robust", NULL};
  static const char* const flags[] = {"false", "true", NULL};
  static const char* const dynamics[] = {"robot", "mujoco", NULL};
  v->controller = read_choice(m, instance, "controller", "none", ctrls);
  v->dynamics = read_choice(m, instance, "dynamics", "robot", dynamics);
  if (v->controller < 0 || v->dynamics < 0) return -1;
  /* design and sampling_aware: checked here, and left to the core's robot controller spec
     (its defaults) when absent */
  const char* design = attr(m, instance, "design");
  const char* sampled = attr(m, instance, "sampling_aware");
  if ((design && read_choice(m, instance, "design", NULL, designs) < 0) ||
      (sampled && read_choice(m, instance, "sampling_aware", NULL, flags) < 0))
    return -1;
  if (v->controller == CTRL_NONE) return 0;
  char who[64];
  snprintf(who, sizeof who, "controller '%s'", ctrls[v->controller]);
  if (make_robot(m, instance, v, who)) return -1;
  char spec[160];
  int len = snprintf(spec, sizeof spec, "kind = \"%s\"\n", ctrls[v->controller]);
  if (design) len += snprintf(spec + len, sizeof spec - (size_t)len, "design = \"%s\"\n", design);
  if (sampled)
    snprintf(spec + len, sizeof spec - (size_t)len, "sampling_aware = %s\n", sampled);
  VstStatus s = vst_robot_controller_create_from_spec(v->robot, spec, v->sigma0, NULL,
                                                      (size_t)v->n, v->control_dt, &v->ctrl);
  if (s != VST_OK) return vst_fail("controller", ctrls[v->controller], s);
  if (v->dynamics == DYN_MUJOCO) return make_scratch(m, v);
  return 0;
}

/* The collision observer (docs/safety.md): observer_gain K_O (1/s, > 0; one or one per
   actuator; absent: no observer), observer_threshold (N m, > 0 or inf: never; default
   inf, observe only), observer_band "low_hz high_hz" (a band-pass on r before the
   thresholds; high_hz inf: no low-pass) and reaction (none, stiffness: the softest
   presets, float: motor torque g(q) only, retract: every link reference held at
   retract_distance (rad, > 0; default VST_RETRACT_DISTANCE) times r / max |r| past the
   q at detection, away from the obstacle; from the control step after a detection).
   It takes the robot's link model (attribute 'robot'), the measured q, dq and the
   spring torque from the measured deflection through the element, never MuJoCo's
   contact forces. */
static int read_observer(const mjModel* m, int instance, Vsp* v) {
  static const char* const reactions[] = {"none", "stiffness", "float", "retract", NULL};
  static const char* const needs[] = {"observer_threshold", "observer_band", "reaction",
                                      "retract_distance"};
  if (!attr(m, instance, "observer_gain")) {
    for (int i = 0; i < 4; i++) {
      if (attr(m, instance, needs[i])) {
        mju_warning("%s: attribute '%s' needs the observer: give observer_gain (K_O, 1/s)",
                    VSP_NAME, needs[i]);
        return -1;
      }
    }
    return 0;
  }
  v->reaction = read_choice(m, instance, "reaction", "none", reactions);
  if (v->reaction < 0) return -1;
  if (read_numbers(m, instance, "retract_distance", 1, VST_RETRACT_DISTANCE,
                   &v->retract_distance)) {
    return -1;
  }
  if (!(v->retract_distance > 0.0)) {
    mju_warning("%s: attribute 'retract_distance' = %g must be > 0 (rad)", VSP_NAME,
                v->retract_distance);
    return -1;
  }
  if (attr(m, instance, "retract_distance") && v->reaction != REACT_RETRACT) {
    mju_warning("%s: attribute 'retract_distance' needs reaction 'retract'", VSP_NAME);
    return -1;
  }
  if (v->reaction == REACT_RETRACT && v->controller == CTRL_NONE) {
    mju_warning("%s: attribute 'reaction' = 'retract' needs a controller to follow the "
                "retracted reference (controller 'none' has none)", VSP_NAME);
    return -1;
  }
  double gain[VSP_MAX_JOINTS], thr[VSP_MAX_JOINTS], band[2] = {0.0, INFINITY};
  if (read_numbers(m, instance, "observer_gain", v->n, 0.0, gain) ||
      read_values(m, instance, "observer_threshold", v->n, 1, INFINITY, 1, thr)) {
    return -1;
  }
  for (int i = 0; i < v->n; i++) {
    if (!(gain[i] > 0.0)) {
      mju_warning("%s: attribute 'observer_gain' = %g (actuator %d) must be > 0 (1/s)",
                  VSP_NAME, gain[i], i);
      return -1;
    }
    if (!(thr[i] > 0.0)) {
      mju_warning("%s: attribute 'observer_threshold' = %g (actuator %d) must be > 0 (N m; "
                  "inf: never)", VSP_NAME, thr[i], i);
      return -1;
    }
  }
  const char* band_text = attr(m, instance, "observer_band");
  if (band_text && read_values(m, instance, "observer_band", 1, 2, 0.0, 1, band)) return -1;
  if (make_robot(m, instance, v, "the observer (observer_gain)")) return -1;
  VstStatus s = vst_observer_create(v->robot, gain, thr, (size_t)v->n, &v->obs);
  if (s != VST_OK) return vst_fail("observer_gain", attr(m, instance, "observer_gain"), s);
  if (band_text) {
    s = vst_observer_set_band(v->obs, band[0], band[1]);
    if (s != VST_OK) return vst_fail("observer_band", band_text, s);
  }
  for (int i = 0; i < v->n; i++) {
    s = vst_joint_sigma_from_fraction(v->joints[i], 0.0, &v->softest[i]);
    if (s != VST_OK) return vst_fail("reaction", "stiffness", s);
  }
  return 0;
}

/* ---------------------------------------------------------------- callbacks -- */

static int vsp_nstate(const mjModel* m, int instance) {
  int n = count_actuators(m, instance);
  return ST_RETRACT(n) + n;
}

static void vsp_reset(const mjModel* m, mjtNum* st, void* data, int instance) {
  (void)m;
  (void)instance;
  Vsp* v = (Vsp*)data;
  if (!v) return;
  st[ST_K] = 0;
  st[ST_SUB] = 0;
  st[ST_PENDING] = 1;
  for (int i = 0; i < v->n; i++) {
    st[ST_HEAD + i] = 0.0;
    st[ST_HEAD + v->n + i] = v->sigma0[i];
    st[ST_HEAD + 2 * v->n + i] = 0.0;
  }
  for (int i = ST_R(v->n); i < ST_RETRACT(v->n) + v->n; i++) st[i] = 0.0;
  if (v->ctrl) vst_robot_controller_reset(v->ctrl);
  if (v->obs) vst_observer_reset(v->obs);
  v->obs_k = -1.0;
  v->warned = 0;
}

/* The instance's configuration, validated; NULL after a warning naming the attribute. */
static Vsp* vsp_build(const mjModel* m, int instance) {
  if (mj_version() != mjVERSION_HEADER) {
    mju_warning("%s: built against MuJoCo %d, loaded into MuJoCo %d: rebuild the plugin",
                VSP_NAME, mjVERSION_HEADER, mj_version());
    return NULL;
  }
  Vsp* v = (Vsp*)calloc(1, sizeof(Vsp));
  if (!v) return NULL;
  if (read_actuators(m, instance, v) || read_joints(m, instance, v) ||
      read_sigma(m, instance, v) || read_timing(m, instance, v) ||
      read_reference(m, instance, v) || read_controller(m, instance, v) ||
      read_observer(m, instance, v)) {
    vsp_free(v);
    return NULL;
  }
  return v;
}

static int vsp_init(const mjModel* m, mjData* d, int instance) {
  if (g_scratch) { /* a scratch mjData of this plugin: no actuators run on it */
    d->plugin_data[instance] = 0;
    return 0;
  }
  Vsp* v = vsp_build(m, instance);
  if (!v) return -1;
  d->plugin_data[instance] = (uintptr_t)v;
  vsp_reset(m, d->plugin_state + m->plugin_stateadr[instance], v, instance);
  return 0;
}

/* mj_copyData: the copy gets its own handles (the command and counters are in
   plugin_state, which MuJoCo copies; the controllers' warm starts restart). */
static void vsp_copy(mjData* dest, const mjModel* m, const mjData* src, int instance) {
  (void)src;
  if (dest->plugin_data[instance]) return;
  Vsp* v = vsp_build(m, instance);
  if (v) v->obs_k = -1.0; /* the copy's observer starts afresh at its next control instant */
  dest->plugin_data[instance] = (uintptr_t)v;
}

static void vsp_destroy(mjData* d, int instance) {
  vsp_free((Vsp*)d->plugin_data[instance]);
  d->plugin_data[instance] = 0;
}

static void warn_once(Vsp* v, const char* what, VstStatus s) {
  if (v->warned) return;
  v->warned = 1;
  char msg[VST_ERROR_MESSAGE_CAPACITY];
  vst_last_error_message(msg, sizeof msg);
  mju_warning("%s: %s failed: %s (%s); the actuators hold their last command", VSP_NAME,
              what, msg, vst_status_name((int32_t)s));
}

/* dynamics="mujoco": the driven joints' entries of mj_rne (M(q) qacc + c(q, qvel)) on
   the scratch data at (qs, vs, as), the other joints as the scratch holds them (the
   measured positions, at rest). */
static void rne_at(const mjModel* m, Vsp* v, const double* q, const double* dq,
                   const double* ddq, double* out) {
  mjData* s = v->scratch;
  for (int i = 0; i < v->n; i++) {
    s->qpos[v->qadr[i]] = q[i];
    s->qvel[v->vadr[i]] = dq ? dq[i] : 0.0;
    s->qacc[v->vadr[i]] = ddq ? ddq[i] : 0.0;
  }
  mj_kinematics(m, s);
  mj_comPos(m, s);
  mj_comVel(m, s);
  mj_rne(m, s, 1, v->rne_out);
  for (int i = 0; i < v->n; i++) out[i] = v->rne_out[v->vadr[i]];
}

/* dynamics="mujoco": MuJoCo's rigid-body terms of this control step into the VstRobotDynamics
   buffers: M(q) from mj_fullM at the measured state (d's qM, computed before the
   actuators), and on the scratch data g(q_d), dg/dq(q_d) (fourth-order central
   differences of g, symmetrised) and tau_d at the reference's Taylor curve points -EPS,
   0, +EPS with its derivatives by the central differences the controller forms itself.
   The PD uses g(q_d) only. */
static void mujoco_terms(const mjModel* m, mjData* d, Vsp* v) {
  int n = v->n, nv = m->nv;
  mjData* s = v->scratch;
  mj_fullM(m, d, v->full_m);
  for (int i = 0; i < n; i++) {
    for (int j = 0; j < n; j++) v->mass[i * n + j] = v->full_m[v->vadr[i] * nv + v->vadr[j]];
    /* model="full": the armature is the transmission's (its J_phi), not the link's */
    if (v->full) v->mass[i * n + i] -= v->armature[i];
  }
  mju_copy(s->qpos, d->qpos, m->nq);
  mju_zero(s->qvel, nv);
  mju_zero(s->qacc, nv);
  if (m->nmocap) {
    mju_copy(s->mocap_pos, d->mocap_pos, 3 * m->nmocap);
    mju_copy(s->mocap_quat, d->mocap_quat, 4 * m->nmocap);
  }
  for (int i = 0; i < n; i++) v->qs[i] = v->samples[i].q;
  rne_at(m, v, v->qs, NULL, NULL, v->grav);
  if (v->controller == CTRL_PD) {
    for (int i = 0; i < n; i++) {
      for (int j = 0; j < n; j++) v->jac[i * n + j] = 0.0;
      v->tau3[1][i] = v->grav[i];
      v->dtau[i] = v->ddtau[i] = 0.0;
    }
    return;
  }
  const double h = VSP_GRAVITY_STEP;
  for (int j = 0; j < n; j++) { /* column j: (8 (g(+h) - g(-h)) - (g(+2h) - g(-2h))) / 12h */
    for (int i = 0; i < n; i++) v->jac[i * n + j] = 0.0;
    static const double kSteps[2] = {1.0, 2.0}, kWeights[2] = {8.0, -1.0};
    for (int k = 0; k < 2; k++) {
      v->qs[j] = v->samples[j].q + kSteps[k] * h;
      rne_at(m, v, v->qs, NULL, NULL, v->gp);
      v->qs[j] = v->samples[j].q - kSteps[k] * h;
      rne_at(m, v, v->qs, NULL, NULL, v->gm);
      v->qs[j] = v->samples[j].q;
      for (int i = 0; i < n; i++) v->jac[i * n + j] += kWeights[k] * (v->gp[i] - v->gm[i]);
    }
    for (int i = 0; i < n; i++) v->jac[i * n + j] /= 12.0 * h;
  }
  for (int i = 0; i < n; i++) { /* dg/dq is symmetric (a Hessian of the potential) */
    for (int j = i + 1; j < n; j++) {
      double a = 0.5 * (v->jac[i * n + j] + v->jac[j * n + i]);
      v->jac[i * n + j] = v->jac[j * n + i] = a;
    }
  }
  for (int k = 0; k < 3; k++) { /* the reference's Taylor curve at s = -EPS, 0, +EPS */
    double e = (k - 1) * VSP_TAU_EPS, e2 = e * e / 2.0, e3 = e * e * e / 6.0;
    double e4 = e * e * e * e / 24.0;
    for (int i = 0; i < n; i++) {
      const VstReferenceSample* r = &v->samples[i];
      v->qs[i] = r->q + e * r->dq + e2 * r->ddq + e3 * r->d3q + e4 * r->d4q;
      v->vs[i] = r->dq + e * r->ddq + e2 * r->d3q + e3 * r->d4q;
      v->as[i] = r->ddq + e * r->d3q + e2 * r->d4q;
    }
    rne_at(m, v, v->qs, v->vs, v->as, v->tau3[k]);
  }
  for (int i = 0; i < n; i++) {
    double lo = v->tau3[0][i], z = v->tau3[1][i], hi = v->tau3[2][i];
    v->dtau[i] = (hi - lo) / (2.0 * VSP_TAU_EPS);
    v->ddtau[i] = (hi - 2.0 * z + lo) / (VSP_TAU_EPS * VSP_TAU_EPS);
  }
}

/* The controller's command at t on `meas` into plugin_state, on the reference (or on the
   held q `hold`, when not NULL); 0, or -1 after a warning (the command is then held). */
static int run_control_law(const mjModel* m, mjData* d, Vsp* v, mjtNum* st,
                           const VstRobotMeasurement* meas, double t, const double* hold) {
  int n = v->n;
  double* tau = st + ST_HEAD;
  double* sigma = st + ST_HEAD + n;
  for (int i = 0; i < n; i++) {
    if (hold) { /* the retract reaction's reference, held */
      VstReferenceSample r = {hold[i], 0.0, 0.0, 0.0, 0.0};
      v->samples[i] = r;
    } else if (v->ref_kind == REF_CTRL) {
      VstReferenceSample r = {d->ctrl[v->act_id[i]], 0.0, 0.0, 0.0, 0.0};
      v->samples[i] = r;
    } else {
      VstStatus s = vst_reference_sample(&v->ref[i], t, &v->samples[i]);
      if (s != VST_OK) {
        warn_once(v, "reference", s);
        return -1;
      }
    }
  }
  VstRobotCommand cmd = {sizeof(VstRobotCommand), (size_t)n, v->tau_cmd, v->sigma_cmd, NULL,
                         NULL};
  VstStatus s;
  if (v->dynamics == DYN_MUJOCO) {
    mujoco_terms(m, d, v);
    VstRobotDynamics dyn = {sizeof(VstRobotDynamics), (size_t)n, v->mass, v->grav, v->jac,
                            v->tau3[1], v->dtau, v->ddtau};
    s = vst_robot_controller_step_dynamics(v->ctrl, meas, v->samples, (size_t)n, &dyn, &cmd);
  } else {
    s = vst_robot_controller_step(v->ctrl, meas, v->samples, (size_t)n, &cmd);
  }
  if (s != VST_OK) {
    warn_once(v, "controller step", s);
    return -1;
  }
  for (int i = 0; i < n; i++) { /* the ideal adjuster's clamp to the range read at init */
    tau[i] = v->tau_cmd[i];
    sigma[i] = fmin(fmax(v->sigma_cmd[i], v->sigma_lo[i]), v->sigma_hi[i]);
  }
  return 0;
}

/* The collision observer's step at the control instant k on `meas` (a later instant than
   its last, else it restarts: mj_resetData, start_at, a copy): the residual, band-passed
   residual and automatic threshold into plugin_state, and the first detection. Returns
   1 on the step that first crosses a threshold, else 0. */
static int observe(Vsp* v, mjtNum* st, const VstRobotMeasurement* meas) {
  int n = v->n;
  if (st[ST_K] <= v->obs_k) {
    vst_observer_reset(v->obs);
    for (int i = ST_R(n); i < ST_RETRACT(n) + n; i++) st[i] = 0.0;
  }
  v->obs_k = st[ST_K];
  int32_t fresh = 0;
  VstStatus s = vst_observer_step(v->obs, meas, v->residual, (size_t)n, &fresh);
  if (s != VST_OK) {
    warn_once(v, "observer step", s);
    return 0;
  }
  for (int i = 0; i < n; i++) st[ST_R(n) + i] = v->residual[i];
  vst_observer_filtered(v->obs, st + ST_RF(n), (size_t)n);
  vst_observer_auto_threshold(v->obs, st + ST_AUTO(n), (size_t)n);
  vst_observer_gravity(v->obs, v->obs_gravity, (size_t)n);
  if (fresh && st[ST_DET(n)] == 0.0) { /* the first (a copy's observer may detect again) */
    VstDetection det = {0};
    det.struct_size = sizeof det;
    vst_observer_detection(v->obs, &det);
    mjtNum* out = st + ST_DET(n);
    out[0] = 1.0;
    out[1] = det.t;
    out[2] = (double)det.joint;
    out[3] = det.sign;
    out[4] = det.residual;
    /* retract: away from the obstacle along the filtered residual (the core's rule) */
    const mjtNum* rf = st + ST_RF(n);
    double scale = 0.0;
    for (int i = 0; i < n; i++) scale = fmax(scale, fabs(rf[i]));
    for (int i = 0; i < n; i++) {
      st[ST_RETRACT(n) + i] =
          meas->q[i] + (scale > 0.0 ? v->retract_distance * rf[i] / scale : 0.0);
    }
  }
  return fresh != 0;
}

/* The controller at the control instant t = k * control_dt (the state of this evaluation:
   the first of the step, when the previous step ended on a control instant), after the
   observer; after a detection at an earlier instant its reaction replaces part of the
   command (the core's ObservedController: from the control step after the detection). */
static void run_controller(const mjModel* m, mjData* d, Vsp* v, mjtNum* st) {
  int n = v->n;
  double t = st[ST_K] * v->control_dt;
  double* tau = st + ST_HEAD;
  double* sigma = st + ST_HEAD + n;
  if (v->controller == CTRL_NONE && !v->obs) {
    for (int i = 0; i < n; i++) {
      tau[i] = 0.0;
      sigma[i] = v->sigma0[i];
    }
    return;
  }
  for (int i = 0; i < n; i++) {
    int a = m->actuator_actadr[v->act_id[i]];
    v->q[i] = d->qpos[v->qadr[i]];
    v->dq[i] = d->qvel[v->vadr[i]];
    v->theta[i] = v->q[i] + d->act[a];
    v->dtheta[i] = d->act[a + 1];
    v->sigma[i] = sigma[i];
    if (v->full) { /* act[1] is the motor momentum: dtheta from it (no forces needed) */
      VstState x = {v->theta[i], v->q[i], sigma[i], 0.0, v->dq[i], 0.0};
      VstStatus s = vst_plant_motor_velocity(v->plants[i], &x, d->act[a + 1], &v->dtheta[i]);
      if (s != VST_OK) {
        warn_once(v, "motor velocity", s);
        return;
      }
    }
  }
  VstRobotMeasurement meas = {sizeof(VstRobotMeasurement), (size_t)n, t, v->theta,
                              v->dtheta, v->q, v->dq, v->sigma};
  int reacting = 0;
  if (v->obs) {
    /* a detection at an earlier instant (this one's reacts from the next) */
    reacting = st[ST_DET(n)] != 0.0 && st[ST_K] > v->obs_k;
    int fresh = observe(v, st, &meas);
    reacting = reacting && !fresh;
  }
  if (v->controller == CTRL_NONE) {
    for (int i = 0; i < n; i++) {
      tau[i] = 0.0;
      sigma[i] = v->sigma0[i];
    }
  } else if (run_control_law(m, d, v, st, &meas, t,
                             reacting && v->reaction == REACT_RETRACT ? st + ST_RETRACT(n)
                                                                      : NULL)) {
    return; /* failed: the command is held (warned once) */
  }
  if (!reacting) return;
  for (int i = 0; i < n; i++) {
    if (v->reaction == REACT_STIFFNESS) sigma[i] = v->softest[i];
    if (v->reaction == REACT_FLOAT) tau[i] = v->obs_gravity[i]; /* saturated by the plant */
  }
}

/* Actuator i (act address a): its link force, held until compute, and act_dot. */
static void actuate(Vsp* v, mjData* d, int a, int i, double force, double dphi,
                    double dmotor) {
  v->force[i] = force;
  d->act_dot[a] = dphi;
  d->act_dot[a + 1] = dmotor;
}

/* model="full": act_dot = [dtheta - dq, f_theta + c] and the link force in momentum form
   (vst_plant_momentum_form). MuJoCo applies the joint's armature; the part of a(phi) it
   does not (a cam's roller varies J_phi with phi) acts on the last computed qacc. */
static void full_act_dot(const mjModel* m, mjData* d, Vsp* v, mjtNum* st) {
  int n = v->n;
  for (int i = 0; i < n; i++) {
    int a = m->actuator_actadr[v->act_id[i]];
    double q = d->qpos[v->qadr[i]], dq = d->qvel[v->vadr[i]];
    VstState x = {q + d->act[a], q, st[ST_HEAD + n + i], 0.0, dq, 0.0};
    VstMomentumForm f = {0};
    f.struct_size = sizeof f;
    VstStatus s = vst_plant_momentum_form(v->plants[i], &x, d->act[a + 1], st[ST_HEAD + i], 0.0,
                                          &f);
    if (s != VST_OK) { /* warned once; this actuator rests */
      warn_once(v, "transmission", s);
      actuate(v, d, a, i, 0.0, 0.0, 0.0);
      continue;
    }
    st[ST_HEAD + 2 * n + i] = f.potential;
    actuate(v, d, a, i, f.link_force - (f.armature - v->armature[i]) * d->qacc[v->vadr[i]],
            f.dtheta - dq, f.dp_theta);
  }
}

/* act_dot and the link torques (MuJoCo calls act_dot first, then compute). */
static void vsp_act_dot(const mjModel* m, mjData* d, int instance) {
  Vsp* v = (Vsp*)d->plugin_data[instance];
  if (!v) return;
  mjtNum* st = d->plugin_state + m->plugin_stateadr[instance];
  int n = v->n;
  if (st[ST_PENDING] != 0) {
    run_controller(m, d, v, st);
    st[ST_PENDING] = 0;
  }
  if (v->full) {
    full_act_dot(m, d, v, st);
    return;
  }
  for (int i = 0; i < n; i++) {
    int a = m->actuator_actadr[v->act_id[i]];
    double q = d->qpos[v->qadr[i]], dq = d->qvel[v->vadr[i]];
    VstState x = {q + d->act[a], q, st[ST_HEAD + n + i], d->act[a + 1], dq, 0.0};
    VstTransmission tr = {0};
    tr.struct_size = sizeof tr;
    VstStatus s = vst_plant_transmission(v->plants[i], &x, st[ST_HEAD + i], 0.0, &tr);
    if (s != VST_OK) { /* warned once; this actuator rests */
      warn_once(v, "transmission", s);
      actuate(v, d, a, i, 0.0, 0.0, 0.0);
      continue;
    }
    st[ST_HEAD + 2 * n + i] = tr.potential;
    actuate(v, d, a, i, tr.f_q, x.dtheta - dq, tr.f_theta / tr.j_theta);
  }
}

static void vsp_compute(const mjModel* m, mjData* d, int instance, int capability_bit) {
  (void)capability_bit;
  Vsp* v = (Vsp*)d->plugin_data[instance];
  if (!v) return;
  for (int i = 0; i < v->n; i++) d->actuator_force[v->act_id[i]] = v->force[i];
  (void)m;
}

/* After each mj_step: count physics steps, flag the next control instant. */
static void vsp_advance(const mjModel* m, mjData* d, int instance) {
  Vsp* v = (Vsp*)d->plugin_data[instance];
  if (!v) return;
  mjtNum* st = d->plugin_state + m->plugin_stateadr[instance];
  st[ST_SUB] += 1;
  if (st[ST_SUB] >= v->n_sub) {
    st[ST_SUB] = 0;
    st[ST_K] += 1;
    st[ST_PENDING] = 1;
  }
}

/* Referenced from Rust so that the linker keeps this object (and its constructor). */
int vst_mujoco_plugin_version(void) { return mjVERSION_HEADER; }

mjPLUGIN_LIB_INIT(varistiff_vsa) {
  mjpPlugin p;
  mjp_defaultPlugin(&p);
  p.name = VSP_NAME;
  p.capabilityflags |= mjPLUGIN_ACTUATOR;
  p.nattribute = N_ATTRIBUTES;
  p.attributes = kAttributes;
  p.nstate = vsp_nstate;
  p.init = vsp_init;
  p.destroy = vsp_destroy;
  p.copy = vsp_copy;
  p.reset = vsp_reset;
  p.compute = vsp_compute;
  p.advance = vsp_advance;
  p.actuator_act_dot = vsp_act_dot;
  mjp_registerPlugin(&p);
}
