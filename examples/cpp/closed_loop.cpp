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

// The columns of trajectory.csv are every logged signal in the core's order
// (varistiff::signal_names; python/varistiff/results/joint.py COLUMNS reads the same list).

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
        config.eval_budget = 0;  // the CLI's unbounded optimiser, as the C example's default
        auto ctrl = varistiff::Controller::state_feedback(joint, config);
        varistiff::Plant plant(joint, varistiff::Plant::default_config());
        plant.set_state(VstState{0.0, 0.0, sigma, 0.0, 0.0, 0.0}, 0.0);
        VstReference ref{};  // the core's default step (the CLI's), 0 -> 0.5 rad
        varistiff::check(vst_reference_default(VST_REFERENCE_SMOOTH_STEP, &ref),
                         "vst_reference_default");
        const double control_dt = 1.0 / 1000.0, physics_dt = 1.0 / 10000.0;
        uint32_t n_sub = 0, n_periods = 0;
        varistiff::check(vst_sim_timing(control_dt, physics_dt, duration, &n_sub, &n_periods),
                         "vst_sim_timing");
        const auto names = varistiff::signal_names();
        for (size_t c = 0; c < names.size(); c++) std::printf("%s%s", c ? "," : "", names[c]);
        std::printf("\n");
        std::vector<double> row;  // sized once by the first log_row, then reused
        for (uint32_t k = 0; k <= n_periods; k++) {
            const double t = static_cast<double>(k) * control_dt;
            const auto r = varistiff::sample(ref, t);
            VstCommand cmd{};
            if (auto st = ctrl.step(plant.measure(t), r, cmd); !st) {
                std::fprintf(stderr, "closed_loop_cpp: step: %s: %s\n", st.name(), st.message().c_str());
                return 2;
            }
            plant.apply(cmd);
            plant.log_row(t, cmd, r.q, row);
            for (size_t c = 0; c < row.size(); c++) std::printf("%s%.17g", c ? "," : "", row[c]);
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
