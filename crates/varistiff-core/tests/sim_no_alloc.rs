//! The simulation step loop allocates nothing: a run of 10x the length makes exactly as
//! many heap allocations as a short one (only the result buffers, allocated up front).

use varistiff_core::catalog;
use varistiff_core::dynamics::{Adjuster, Dissipation, Gravity, ModelKind, Plant, PlantParams};
use varistiff_core::sim::{
    simulate, Channels, ExternalTorque, OpenLoop, Reference, Scenario, SensorNoise, SimConfig,
};
use varistiff_test_support::thread_allocations;

fn allocations_of_a_run(duration: f64) -> usize {
    let vs = catalog::vs_joint().unwrap();
    let p = PlantParams {
        gravity: Gravity::pendulum(1.0, 0.3, 9.81).unwrap(),
        dissipation: Dissipation {
            d_phi: 0.1,
            fc_q: 0.1,
            ..Dissipation::default()
        },
        adjuster: Adjuster::PdServo {
            kp: 200.0,
            kd: 0.3,
            tau_max: 1e4,
            load_compensation: true,
        },
        ..PlantParams::new(ModelKind::Full)
    };
    let plant = Plant::new(vs, p).unwrap();
    let scen = Scenario {
        reference: Reference::SmoothStep {
            q0: 0.0,
            q1: 0.3,
            t0: 0.0,
            duration: 0.5,
        },
        disturbance: ExternalTorque::Wall {
            q_wall: 0.2,
            stiffness: 1e3,
            damping: 5.0,
            blend: 1e-3,
            side: 1.0,
        },
        ..Scenario::hold(0.0, 0.015)
    };
    let cfg = SimConfig {
        noise: Some(SensorNoise {
            std: Channels {
                q: 1e-4,
                ..Channels::default()
            },
            ..SensorNoise::default()
        }),
        ..SimConfig::with_duration(duration)
    };
    let mut c = OpenLoop::new(2.0, 0.015).unwrap();
    let before = thread_allocations();
    let r = simulate(&plant, &mut c, &scen, &cfg).unwrap();
    let after = thread_allocations();
    assert!(r.completed(), "{:?}", r.error);
    drop(r);
    after - before
}

#[test]
fn step_loop_does_not_allocate() {
    let short = allocations_of_a_run(0.1);
    let long = allocations_of_a_run(1.0);
    assert!(short > 0, "the result buffers are allocated");
    assert_eq!(short, long);
}
