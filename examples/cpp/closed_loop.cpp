// examples/c/closed_loop.c through the C++17 wrapper: the scheduled controller against the
// plant, printing the trajectory.csv columns of `varistiff simulate`.
// usage: closed_loop_cpp --joint NAME [--preset P] [--duration S]
#include "varistiff.hpp"

#include <array>
#include <cstdio>
#include <stdexcept>
#include <cstdlib>
#include <cstring>
#include <string>

// The columns of trajectory.csv (python/varistiff/results.py COLUMNS).
static const std::array<const char *, 23> COLUMNS = {
    "t",   "theta", "q",     "sigma",   "phi",     "dtheta", "dq",    "dsigma",
    "tau", "k_phi", "tau_m", "tau_sigma", "tau_ext", "q_d",  "theta_d", "E_kin",
    "E_pot", "E_diss", "kp", "kd",      "kt",      "ks",     "bounds_active",
};

int main(int argc, char **argv) {
    std::string joint_name;
    double preset = 1.0, duration = 3.0;
    for (int i = 1; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--joint")) joint_name = argv[i + 1];
        else if (!std::strcmp(argv[i], "--preset")) preset = std::atof(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--duration")) duration = std::atof(argv[i + 1]);
        else {
            std::fprintf(stderr, "closed_loop_cpp: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    try {
        auto joint = varistiff::Joint::builtin(joint_name.c_str());
        const double sigma = joint.sigma_from_fraction(preset);
        auto config = joint.default_controller_config();
        config.sigma = sigma;
        auto ctrl = varistiff::Controller::state_feedback(joint, config);
        varistiff::Plant plant(joint, varistiff::Plant::default_config());
        plant.set_state(VstState{0.0, 0.0, sigma, 0.0, 0.0, 0.0}, 0.0);
        const VstReference ref{VST_REFERENCE_SMOOTH_STEP, 0.0, 0.5, 0.5, 0.5, 0.0, 0.0};
        const double control_dt = 1.0 / 1000.0, physics_dt = 1.0 / 10000.0;
        uint32_t n_sub = 0, n_periods = 0;
        varistiff::check(vst_sim_timing(control_dt, physics_dt, duration, &n_sub, &n_periods),
                         "vst_sim_timing");
        const auto names = varistiff::signal_names();
        std::array<size_t, COLUMNS.size()> col{};
        for (size_t c = 0; c < COLUMNS.size(); c++) {
            col[c] = names.size();
            for (size_t i = 0; i < names.size(); i++)
                if (!std::strcmp(names[i], COLUMNS[c])) col[c] = i;
            if (col[c] == names.size()) throw std::runtime_error(std::string("no signal ") + COLUMNS[c]);
            std::printf("%s%s", c ? "," : "", COLUMNS[c]);
        }
        std::printf("\n");
        for (uint32_t k = 0; k <= n_periods; k++) {
            const double t = static_cast<double>(k) * control_dt;
            const auto r = varistiff::sample(ref, t);
            VstCommand cmd{};
            if (auto st = ctrl.step(plant.measure(t), r, cmd); !st) {
                std::fprintf(stderr, "closed_loop_cpp: step: %s: %s\n", st.name(), st.message().c_str());
                return 2;
            }
            plant.apply(cmd);
            const auto row = plant.log_row(t, cmd, r.q);
            for (size_t c = 0; c < col.size(); c++) std::printf("%s%.17g", c ? "," : "", row[col[c]]);
            std::printf("\n");
            if (k == n_periods) break;
            plant.step(physics_dt, n_sub);
        }
    } catch (const std::exception &e) {
        std::fprintf(stderr, "closed_loop_cpp: %s\n", e.what());
        return 2;
    }
    return 0;
}
