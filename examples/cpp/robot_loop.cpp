// examples/c/robot_loop.c through the C++17 wrapper: an arm with a VSA in every joint (the
// robot from a URDF, its controller and the robot as a plant) in a 1 kHz loop with RK4 at
// 10 kHz. Every joint follows the library's smooth step of AMPLITUDE rad from 0.2 s lasting
// 0.5 s. Prints the final link angles, the largest |q - q_d| at the end and the controller
// step time p50 / p99 / max (us), as the C example does.
//
// usage: robot_loop_cpp URDF [--joint NAME] [--controller KIND (a core kind, default modal)]
//                            [--preset P] [--amplitude A] [--duration T]
#include "varistiff.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

int main(int argc, char **argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: robot_loop_cpp URDF [--joint NAME] [--controller KIND] "
                             "[--preset P] [--amplitude A] [--duration T] "
                             "[--sampling-aware 0|1]\n");
        return 2;
    }
    const char *urdf = argv[1];
    std::string joint_name = "vs_joint", kind_name = "modal";
    double preset = 0.5, amplitude = 0.2, duration = 1.5;
    bool sampling_aware = false;
    for (int i = 2; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--joint")) joint_name = argv[i + 1];
        else if (!std::strcmp(argv[i], "--controller")) kind_name = argv[i + 1];
        else if (!std::strcmp(argv[i], "--preset")) preset = std::atof(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--amplitude")) amplitude = std::atof(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--duration")) duration = std::atof(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--sampling-aware")) sampling_aware = std::atoi(argv[i + 1]);
        else {
            std::fprintf(stderr, "robot_loop_cpp: unknown option %s\n", argv[i]);
            return 2;
        }
    }
    try {
        const auto joint = varistiff::Joint::builtin(joint_name.c_str());
        const auto robot = varistiff::Robot::uniform(urdf, joint);
        const size_t n = robot.dof();
        const std::vector<double> sigma(n, joint.sigma_from_fraction(preset));
        // the gains designed for the 1 kHz sampled loop, or the paper's continuous design
        const std::string spec = "kind = \"" + kind_name + "\"\ndesign = \"paper\"\n" +
                                 "sampling_aware = " + (sampling_aware ? "true" : "false");
        varistiff::RobotController ctrl(robot, spec, sigma, 1e-3);
        std::vector<double> state(6 * n, 0.0);
        std::copy(sigma.begin(), sigma.end(), state.begin() + 2 * static_cast<long>(n));
        varistiff::RobotPlant plant(robot, state, varistiff::RobotPlant::default_config());

        // the same reference in every joint: the library's C4 smooth step
        const VstReference ref{VST_REFERENCE_SMOOTH_STEP, 0.0, amplitude, 0.2, 0.5, 0.0, 0.0};
        std::vector<VstReferenceSample> refs(n);
        varistiff::RobotCommand cmd(n);
        const double dt = 1e-3;
        const long periods = static_cast<long>(std::floor(duration / dt + 1e-9));
        std::vector<double> times(static_cast<size_t>(periods + 1));
        for (long k = 0; k <= periods; ++k) {
            const double t = static_cast<double>(k) * dt;
            plant.state(state);  // no allocation: state already holds 6 n values
            std::fill(refs.begin(), refs.end(), varistiff::sample(ref, t));
            const auto m = varistiff::robot_measurement(t, state.data(), n);
            const auto a = std::chrono::steady_clock::now();
            const auto st = ctrl.step(m, refs, cmd);
            const auto b = std::chrono::steady_clock::now();
            if (!st) {
                std::fprintf(stderr, "robot_loop_cpp: step: %s: %s\n", st.name(), st.message().c_str());
                return 1;
            }
            times[static_cast<size_t>(k)] = std::chrono::duration<double, std::micro>(b - a).count();
            if (k < periods) plant.advance(cmd, dt);
        }
        double err = 0.0;
        std::printf("q_final");
        for (size_t i = 0; i < n; ++i) {
            std::printf(" %.12f", state[n + i]);
            err = std::fmax(err, std::fabs(state[n + i] - amplitude));
        }
        std::sort(times.begin(), times.end());
        std::printf("\nmax_abs_error %.3e\n", err);
        std::printf("step_us p50 %.2f p99 %.2f max %.2f (%s, %zu joints, %ld steps)\n",
                    times[static_cast<size_t>((periods + 1) / 2)],
                    times[static_cast<size_t>(0.99 * static_cast<double>(periods))],
                    times[static_cast<size_t>(periods)], kind_name.c_str(), n, periods + 1);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "robot_loop_cpp: %s\n", e.what());
        return 1;
    }
    return 0;
}
