// Header-only C++17 RAII wrapper of the varistiff C ABI (include/varistiff.h).
//
// * Handle classes (Joint, Controller, Plant; Robot, RobotController, RobotPlant) are
//   move-only and destroy their handle in the destructor.
// * Errors: everything that allocates or is not on the real-time path (create, reset,
//   configuration, the plant) throws varistiff::Error (status and message). The
//   real-time calls Controller::step and RobotController::step are noexcept and return a
//   varistiff::Status instead (an exception in a 1 kHz loop is not an option);
//   step_or_throw is the throwing form.
// * No call allocates after construction except the Error messages (std::string) and the
//   robot calls that return a std::vector (RobotPlant::state(), urdf_dof).
//
// Real-time contract, units and versioning: docs/embedding.md.
#ifndef VARISTIFF_HPP
#define VARISTIFF_HPP

#include "varistiff.h"

#include <array>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace varistiff {

/// The thread's last error message (empty after a success).
inline std::string last_error_message() {
    char buf[VST_ERROR_MESSAGE_CAPACITY];
    vst_last_error_message(buf, sizeof buf);
    return std::string(buf);
}

/// A failed call: its status code and message.
class Error : public std::runtime_error {
public:
    Error(VstStatus status, const std::string &what)
        : std::runtime_error(what + ": " + vst_status_name(static_cast<int32_t>(status)) + ": " +
                             last_error_message()),
          status_(status) {}
    VstStatus status() const noexcept { return status_; }

private:
    VstStatus status_;
};

/// Throws Error unless `s` is VST_OK.
inline void check(VstStatus s, const char *what) {
    if (s != VST_OK) throw Error(s, what);
}

/// The result of a non-throwing call: contextually true on success.
class [[nodiscard]] Status {
public:
    constexpr explicit Status(VstStatus code) noexcept : code_(code) {}
    constexpr VstStatus code() const noexcept { return code_; }
    constexpr bool ok() const noexcept { return code_ == VST_OK; }
    constexpr explicit operator bool() const noexcept { return ok(); }
    const char *name() const noexcept { return vst_status_name(static_cast<int32_t>(code_)); }
    /// The message (allocates: not for the real-time path).
    std::string message() const { return last_error_message(); }

private:
    VstStatus code_;
};

namespace detail {
/// Owns one handle of type H, destroyed by D.
template <class H, VstStatus (*D)(H **)>
class Handle {
public:
    Handle() noexcept = default;
    explicit Handle(H *p) noexcept : p_(p) {}
    ~Handle() { reset(); }
    Handle(const Handle &) = delete;
    Handle &operator=(const Handle &) = delete;
    Handle(Handle &&o) noexcept : p_(std::exchange(o.p_, nullptr)) {}
    Handle &operator=(Handle &&o) noexcept {
        if (this != &o) {
            reset();
            p_ = std::exchange(o.p_, nullptr);
        }
        return *this;
    }
    H *get() const noexcept { return p_; }
    void reset() noexcept {
        if (p_ != nullptr) (void)D(&p_);
    }

private:
    H *p_ = nullptr;
};
}  // namespace detail

/// A joint model: built in (core catalog) or from its element spec text.
class Joint {
public:
    /// A built-in joint by name (the core catalog's, e.g. "vs_joint"; `varistiff joints`).
    static Joint builtin(const char *name) {
        VstJoint *p = nullptr;
        check(vst_joint_create_builtin(name, &p), "vst_joint_create_builtin");
        return Joint(p);
    }
    /// A joint whose elastic element is a spec text (TOML: the [element] table of a joint
    /// file, e.g. "kind = \"linear\"\nk = 300.0\nphi_max = 0.3"): any element kind.
    static Joint from_spec(const char *element_spec, const VstInertias &inertias,
                           double tau_theta_max) {
        VstJoint *p = nullptr;
        check(vst_joint_create_from_spec(element_spec, &inertias, tau_theta_max, &p),
              "vst_joint_create_from_spec");
        return Joint(p);
    }
    /// sigma of a preset fraction in [0, 1] (1 = stiffest).
    double sigma_from_fraction(double fraction) const {
        double s = 0.0;
        check(vst_joint_sigma_from_fraction(h_.get(), fraction, &s), "vst_joint_sigma_from_fraction");
        return s;
    }
    /// The ABI's default controller configuration for this joint (the CLI's, with the
    /// bounded scheduler budget of a real-time loop; eval_budget = 0: the CLI's optimiser).
    VstControllerConfig default_controller_config() const {
        VstControllerConfig c{};
        check(vst_controller_config_default(h_.get(), &c), "vst_controller_config_default");
        return c;
    }
    const VstJoint *get() const noexcept { return h_.get(); }

private:
    explicit Joint(VstJoint *p) noexcept : h_(p) {}
    detail::Handle<VstJoint, vst_joint_destroy> h_;
};

/// A controller: any kind of the core's controller spec (from_spec), or the real-time
/// configurations of the scheduled state feedback (12) and the motor PD baseline.
class Controller {
public:
    static Controller state_feedback(const Joint &joint, const VstControllerConfig &config) {
        VstController *p = nullptr;
        check(vst_controller_create_state_feedback(joint.get(), &config, &p),
              "vst_controller_create_state_feedback");
        return Controller(p);
    }
    /// Any built-in controller from the core's controller spec as TOML text (e.g.
    /// `kind = "pd"\nkp = 800.0`), with the gravity model `mgl` (N m) and the period
    /// `control_dt` (s) the caller steps at (vst_controller_create_from_spec).
    static Controller from_spec(const Joint &joint, const std::string &spec, double mgl,
                                double control_dt) {
        VstController *p = nullptr;
        check(vst_controller_create_from_spec(joint.get(), spec.c_str(), mgl, control_dt, &p),
              "vst_controller_create_from_spec");
        return Controller(p);
    }
    static Controller pd(const Joint &joint, double mgl, double kp, double kd, double sigma) {
        VstController *p = nullptr;
        check(vst_controller_create_pd(joint.get(), mgl, kp, kd, sigma, &p),
              "vst_controller_create_pd");
        return Controller(p);
    }
    /// One control step (real-time safe: no allocation, no exception). On failure
    /// `command` is unchanged.
    Status step(const VstMeasurement &m, const VstReferenceSample &r, VstCommand &command) noexcept {
        return Status(vst_controller_step(h_.get(), &m, &r, &command));
    }
    /// step, throwing Error on failure (not for the real-time path).
    VstCommand step_or_throw(const VstMeasurement &m, const VstReferenceSample &r) {
        VstCommand c{};
        check(vst_controller_step(h_.get(), &m, &r, &c), "vst_controller_step");
        return c;
    }
    void reset() { check(vst_controller_reset(h_.get()), "vst_controller_reset"); }
    VstController *get() const noexcept { return h_.get(); }

private:
    explicit Controller(VstController *p) noexcept : h_(p) {}
    detail::Handle<VstController, vst_controller_destroy> h_;
};

/// The plant for simulation and hardware-in-the-loop tests (the core's stepped joint plant).
class Plant {
public:
    /// The plant of `joint` with `config` (from default_config(); since ABI 0.3 its
    /// `integrator` = VST_INTEGRATOR_RK4 / _SEMI_IMPLICIT_EULER / _ADAPTIVE with `rtol`,
    /// `atol` chooses the integrator: one step() is one held period of n_steps h).
    Plant(const Joint &joint, VstPlantConfig config) {
        config.struct_size = sizeof config;
        VstPlant *p = nullptr;
        check(vst_plant_create(joint.get(), &config, &p), "vst_plant_create");
        h_ = detail::Handle<VstPlant, vst_plant_destroy>(p);
    }
    static VstPlantConfig default_config() {
        VstPlantConfig c{};
        check(vst_plant_config_default(&c), "vst_plant_config_default");
        return c;
    }
    void set_state(const VstState &s, double t) { check(vst_plant_set_state(h_.get(), &s, t), "vst_plant_set_state"); }
    VstMeasurement measure(double t) const {
        VstMeasurement m{};
        check(vst_plant_measure(h_.get(), t, &m), "vst_plant_measure");
        return m;
    }
    void apply(const VstCommand &c, double tau_ext = 0.0) {
        check(vst_plant_apply_command(h_.get(), &c, tau_ext), "vst_plant_apply_command");
    }
    void step(double h, uint32_t n_steps) { check(vst_plant_step(h_.get(), h, n_steps), "vst_plant_step"); }
    /// The logged row into `row`, resized to vst_signal_count() (allocates on the first
    /// call only: reuse `row` in a real-time loop).
    void log_row(double t, const VstCommand &c, double q_d, std::vector<double> &row) const {
        row.resize(vst_signal_count());
        check(vst_plant_log_row(h_.get(), t, &c, q_d, row.data(), row.size()), "vst_plant_log_row");
    }
    /// The logged row, vst_signal_count() values in the order of signal_names().
    std::vector<double> log_row(double t, const VstCommand &c, double q_d) const {
        std::vector<double> row;
        log_row(t, c, q_d, row);
        return row;
    }
    VstPlant *get() const noexcept { return h_.get(); }

private:
    detail::Handle<VstPlant, vst_plant_destroy> h_;
};

// ---------------------------------------------------------------------------------------
// Robots: a URDF's links with a VSA in every joint (docs/embedding.md, "Robots").

/// The number of actuated joints of the URDF file `urdf_path` (reads the file).
inline size_t urdf_dof(const char *urdf_path) {
    size_t n = 0;
    check(vst_urdf_dof(urdf_path, &n), "vst_urdf_dof");
    return n;
}

/// A robot model: the rigid links of a URDF and one joint per actuated joint (copied).
class Robot {
public:
    /// The robot of `urdf_path` with `joints` (one per actuated joint, in the URDF's tree
    /// order; each is copied, so they need not outlive the robot).
    Robot(const char *urdf_path, const std::vector<const Joint *> &joints,
          VstModelKind model = VST_MODEL_FULL) {
        std::vector<const VstJoint *> raw;
        raw.reserve(joints.size());
        for (const Joint *j : joints) raw.push_back(j != nullptr ? j->get() : nullptr);
        VstRobot *p = nullptr;
        check(vst_robot_create(urdf_path, raw.data(), raw.size(), static_cast<uint32_t>(model), &p),
              "vst_robot_create");
        h_ = detail::Handle<VstRobot, vst_robot_destroy>(p);
        n_ = query_dof();
    }
    /// The robot of `urdf_path` with the same joint in every actuated joint.
    static Robot uniform(const char *urdf_path, const Joint &joint,
                         VstModelKind model = VST_MODEL_FULL) {
        return Robot(urdf_path, std::vector<const Joint *>(urdf_dof(urdf_path), &joint), model);
    }
    /// The number of joints n.
    size_t dof() const noexcept { return n_; }
    const VstRobot *get() const noexcept { return h_.get(); }

private:
    size_t query_dof() const {
        size_t n = 0;
        check(vst_robot_dof(h_.get(), &n), "vst_robot_dof");
        return n;
    }
    detail::Handle<VstRobot, vst_robot_destroy> h_;
    size_t n_ = 0;
};

/// A robot state [theta, q, sigma, dtheta, dq, dsigma] (6 n values, the layout of
/// RobotPlant) seen as the controller's measurement at time t (s). Points into `state`,
/// which must outlive the result; allocates nothing.
inline VstRobotMeasurement robot_measurement(double t, const double *state, size_t n) noexcept {
    return VstRobotMeasurement{sizeof(VstRobotMeasurement), n, t, state, state + 3 * n,
                               state + n, state + 4 * n, state + 2 * n};
}

/// The buffers a robot controller writes its command to (n values each, allocated once
/// here so that the step allocates nothing).
class RobotCommand {
public:
    explicit RobotCommand(size_t n) : tau_theta(n), sigma_d(n), theta_d(n), tau_d(n) {}
    /// Motor torques tau_theta (N m).
    std::vector<double> tau_theta;
    /// Adjuster set-points sigma_d (element units).
    std::vector<double> sigma_d;
    /// Motor position references theta_d (rad).
    std::vector<double> theta_d;
    /// Desired spring torques tau_d (N m).
    std::vector<double> tau_d;
    size_t size() const noexcept { return tau_theta.size(); }
    /// The C view of these buffers (valid while they are not resized).
    VstRobotCommand view() noexcept {
        return VstRobotCommand{sizeof(VstRobotCommand), size(), tau_theta.data(),
                               sigma_d.data(), theta_d.data(), tau_d.data()};
    }
};

/// A robot controller: any kind of the core's robot controller spec.
class RobotController {
public:
    /// The controller of the robot controller spec `spec` (TOML text, e.g.
    /// `kind = "pd"`; "" is the core's default) with the adjuster presets `sigma` (n
    /// values), stepped every `control_dt` (s, > 0; the sampling-aware design's period);
    /// `q_design` (n values, rad; empty: zeros) is where a held-gain kind designs its
    /// gains (vst_robot_controller_create_from_spec).
    RobotController(const Robot &robot, const std::string &spec, const std::vector<double> &sigma,
                    double control_dt, const std::vector<double> &q_design = {}) {
        if (!q_design.empty() && q_design.size() != sigma.size())
            throw Error(VST_ERR_WRONG_SIZE, "RobotController: q_design and sigma differ in size");
        VstRobotController *p = nullptr;
        check(vst_robot_controller_create_from_spec(
                  robot.get(), spec.c_str(), sigma.data(),
                  q_design.empty() ? nullptr : q_design.data(), sigma.size(), control_dt, &p),
              "vst_robot_controller_create_from_spec");
        h_ = detail::Handle<VstRobotController, vst_robot_controller_destroy>(p);
        n_ = sigma.size();
    }
    /// The number of joints n.
    size_t dof() const noexcept { return n_; }
    /// One control step from the n link references `reference` (real-time safe: no
    /// allocation, no exception). On failure `command` is unchanged.
    Status step(const VstRobotMeasurement &m, const VstReferenceSample *reference,
                size_t n_reference, VstRobotCommand &command) noexcept {
        return Status(vst_robot_controller_step(h_.get(), &m, reference, n_reference, &command));
    }
    /// step into `command`'s buffers (real-time safe).
    Status step(const VstRobotMeasurement &m, const std::vector<VstReferenceSample> &reference,
                RobotCommand &command) noexcept {
        VstRobotCommand c = command.view();
        return step(m, reference.data(), reference.size(), c);
    }
    /// step with the rigid-body terms of this step given (`dynamics`: M(q), g(q_d),
    /// dg/dq(q_d), tau_d and its derivatives, e.g. from a physics engine's own model of
    /// the links; vst_robot_controller_step_dynamics). Real-time safe.
    Status step(const VstRobotMeasurement &m, const VstReferenceSample *reference,
                size_t n_reference, const VstRobotDynamics &dynamics,
                VstRobotCommand &command) noexcept {
        return Status(vst_robot_controller_step_dynamics(h_.get(), &m, reference, n_reference,
                                                         &dynamics, &command));
    }
    /// step, throwing Error on failure (not for the real-time path).
    void step_or_throw(const VstRobotMeasurement &m,
                       const std::vector<VstReferenceSample> &reference, RobotCommand &command) {
        VstRobotCommand c = command.view();
        check(vst_robot_controller_step(h_.get(), &m, reference.data(), reference.size(), &c),
              "vst_robot_controller_step");
    }
    /// Clears the internal state (warm starts) before a new run.
    void reset() { check(vst_robot_controller_reset(h_.get()), "vst_robot_controller_reset"); }
    VstRobotController *get() const noexcept { return h_.get(); }

private:
    detail::Handle<VstRobotController, vst_robot_controller_destroy> h_;
    size_t n_ = 0;
};

/// The robot as a plant (simulation, hardware-in-the-loop tests), advanced one period of
/// held inputs at a time.
class RobotPlant {
public:
    /// Integration methods of the plant.
    enum class Integrator : uint32_t { Rk4 = 0, SemiImplicitEuler = 1, Adaptive = 2 };
    /// The plant at `initial` = [theta, q, sigma, dtheta, dq, dsigma] (6 n values), time 0,
    /// integrated with steps of `physics_dt` (s, > 0), or by the adaptive pair at the
    /// core's default tolerances (`physics_dt` then the unit of `duration` only).
    RobotPlant(const Robot &robot, const std::vector<double> &initial, double physics_dt = 1e-4,
               Integrator integrator = Integrator::Rk4) {
        VstRobotPlant *p = nullptr;
        check(vst_robot_plant_create(robot.get(), initial.data(), initial.size(), physics_dt,
                                     static_cast<uint32_t>(integrator), &p),
              "vst_robot_plant_create");
        h_ = detail::Handle<VstRobotPlant, vst_robot_plant_destroy>(p);
        n_ = robot.dof();
    }
    /// The plant at `initial` (6 n values), time 0, integrated as `config` says (its
    /// physics step, integrator and tolerances, divergence bounds; start from
    /// `RobotPlant::default_config()`, the core's defaults).
    RobotPlant(const Robot &robot, const std::vector<double> &initial,
               const VstRobotPlantConfig &config) {
        VstRobotPlant *p = nullptr;
        check(vst_robot_plant_create_with_config(robot.get(), initial.data(), initial.size(),
                                                 &config, &p),
              "vst_robot_plant_create_with_config");
        h_ = detail::Handle<VstRobotPlant, vst_robot_plant_destroy>(p);
        n_ = robot.dof();
    }
    /// The core's plant settings (`vst_robot_plant_config_default`).
    static VstRobotPlantConfig default_config() {
        VstRobotPlantConfig c{};
        check(vst_robot_plant_config_default(&c), "vst_robot_plant_config_default");
        return c;
    }
    /// Integrates `duration` s (a whole number of physics steps) with the motor torques
    /// `tau_theta` (N m) and adjuster set-points `sigma_d` held (n values each).
    void advance(const double *tau_theta, const double *sigma_d, size_t n, double duration) {
        check(vst_robot_plant_advance(h_.get(), tau_theta, sigma_d, n, duration),
              "vst_robot_plant_advance");
    }
    /// advance with a controller's command held.
    void advance(const RobotCommand &c, double duration) {
        advance(c.tau_theta.data(), c.sigma_d.data(), c.size(), duration);
    }
    /// The state into `state` (resized to 6 n, allocates only the first time) and the
    /// time (s), returned.
    double state(std::vector<double> &state) const {
        state.resize(6 * n_);
        double t = 0.0;
        check(vst_robot_plant_state(h_.get(), state.data(), state.size(), &t),
              "vst_robot_plant_state");
        return t;
    }
    /// The state [theta, q, sigma, dtheta, dq, dsigma] (6 n values).
    std::vector<double> state() const {
        std::vector<double> s;
        state(s);
        return s;
    }
    /// The number of joints n.
    size_t dof() const noexcept { return n_; }
    VstRobotPlant *get() const noexcept { return h_.get(); }

private:
    detail::Handle<VstRobotPlant, vst_robot_plant_destroy> h_;
    size_t n_ = 0;
};

/// The sample of a reference at time t.
inline VstReferenceSample sample(const VstReference &r, double t) {
    VstReferenceSample s{};
    check(vst_reference_sample(&r, t, &s), "vst_reference_sample");
    return s;
}

/// The trajectory.csv column names (vst_signal_count() of them, the core's signal table).
inline std::vector<const char *> signal_names() {
    std::vector<const char *> n(vst_signal_count());
    for (size_t i = 0; i < n.size(); i++) n[i] = vst_signal_name(i);
    return n;
}

/// The signals' units, in the order of signal_names().
inline std::vector<const char *> signal_units() {
    std::vector<const char *> u(vst_signal_count());
    for (size_t i = 0; i < u.size(); i++) u[i] = vst_signal_unit(i);
    return u;
}

}  // namespace varistiff

#endif  // VARISTIFF_HPP
