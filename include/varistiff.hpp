// Header-only C++17 RAII wrapper of the varistiff C ABI (include/varistiff.h).
//
// * Handle classes (Joint, Controller, Plant) are move-only and destroy their handle in
//   the destructor.
// * Errors: everything that allocates or is not on the real-time path (create, reset,
//   configuration, the plant) throws varistiff::Error (status and message). The
//   real-time call Controller::step is noexcept and returns a varistiff::Status instead
//   (an exception in a 1 kHz loop is not an option); step_or_throw is the throwing form.
// * No call allocates after construction except the Error messages (std::string).
//
// Real-time contract, units and versioning: docs/embedding.md.
#ifndef VARISTIFF_HPP
#define VARISTIFF_HPP

#include "varistiff.h"

#include <array>
#include <stdexcept>
#include <string>
#include <utility>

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

/// A joint model: built in (core catalog) or from parameters.
class Joint {
public:
    /// A built-in joint: "vs_joint", "qa_joint", "sea", "qbmove", "bavs".
    static Joint builtin(const char *name) {
        VstJoint *p = nullptr;
        check(vst_joint_create_builtin(name, &p), "vst_joint_create_builtin");
        return Joint(p);
    }
    /// A joint from its parameters (struct_size is set here).
    static Joint from_params(VstJointParams params) {
        params.struct_size = sizeof params;
        VstJoint *p = nullptr;
        check(vst_joint_create(&params, &p), "vst_joint_create");
        return Joint(p);
    }
    /// sigma of a preset fraction in [0, 1] (1 = stiffest).
    double sigma_from_fraction(double fraction) const {
        double s = 0.0;
        check(vst_joint_sigma_from_fraction(h_.get(), fraction, &s), "vst_joint_sigma_from_fraction");
        return s;
    }
    /// The CLI's default controller configuration for this joint.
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

/// A controller: scheduled state feedback (12), fixed-gain or motor PD baseline.
class Controller {
public:
    static Controller state_feedback(const Joint &joint, const VstControllerConfig &config) {
        VstController *p = nullptr;
        check(vst_controller_create_state_feedback(joint.get(), &config, &p),
              "vst_controller_create_state_feedback");
        return Controller(p);
    }
    static Controller fixed_gain(const Joint &joint, const VstControllerConfig &config,
                                 const VstGains &gains) {
        VstController *p = nullptr;
        check(vst_controller_create_fixed_gain(joint.get(), &config, &gains, &p),
              "vst_controller_create_fixed_gain");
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

/// The plant for simulation and hardware-in-the-loop tests.
class Plant {
public:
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
    std::array<double, VST_N_SIGNALS> log_row(double t, const VstCommand &c, double q_d) const {
        std::array<double, VST_N_SIGNALS> row{};
        check(vst_plant_log_row(h_.get(), t, &c, q_d, row.data(), row.size()), "vst_plant_log_row");
        return row;
    }
    VstPlant *get() const noexcept { return h_.get(); }

private:
    detail::Handle<VstPlant, vst_plant_destroy> h_;
};

/// The sample of a reference at time t.
inline VstReferenceSample sample(const VstReference &r, double t) {
    VstReferenceSample s{};
    check(vst_reference_sample(&r, t, &s), "vst_reference_sample");
    return s;
}

/// The trajectory.csv column names.
inline std::array<const char *, VST_N_SIGNALS> signal_names() {
    std::array<const char *, VST_N_SIGNALS> n{};
    for (size_t i = 0; i < n.size(); i++) n[i] = vst_signal_name(i);
    return n;
}

}  // namespace varistiff

#endif  // VARISTIFF_HPP
