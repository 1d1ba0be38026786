//! The collision study of docs/safety.md on the test-bed joint (one link, full model, J_q
//! 10 % above the observer's nominal, the test bed's friction, quantised noisy encoders,
//! one step of delay; python/varistiff/sim/testbed.py defaults) and, for the reactions, on
//! planar_2r pushing into a wall. Prints the figures; `cargo run --release --example
//! collision_study` (about a minute on one core).

use varistiff_core::catalog;
use varistiff_core::dynamics::{Dissipation, ModelKind, PlantParams};
use varistiff_core::observer::{ObservedController, ObserverSettings, Reaction};
use varistiff_core::preset::deflection_for_torque;
use varistiff_core::rigid::{gravity_torque, RigidBodyData, RigidBodyModel};
use varistiff_core::robot::{
    simulate_robot, Robot, RobotData, RobotDelayed, RobotMotorPd, RobotResult, RobotScenario,
};
use varistiff_core::sim::{
    Channels, ExternalTorque, PulseShape, Reference, SensorNoise, SimConfig,
};

const TAU: f64 = std::f64::consts::TAU;

fn one_link(j_q: f64, model: ModelKind, dissipation: Dissipation) -> Robot {
    let rigid = RigidBodyModel::single_link("joint", 2.0, 0.3, j_q).unwrap();
    let params = PlantParams {
        dissipation,
        ..PlantParams::new(model)
    };
    Robot::new(rigid, vec![catalog::vs_joint().unwrap()], params).unwrap()
}

fn friction(tmax: f64) -> Dissipation {
    Dissipation {
        d_phi: 0.05,
        tau_f_phi: 0.002 * 72.0,
        b_theta: 0.005 * tmax / 100.0,
        fc_theta: 0.005 * tmax,
        fc_q: 0.0005 * tmax,
        v_s: 1e-3,
        ..Dissipation::default()
    }
}

fn config(seed: u64, duration: f64) -> SimConfig {
    let z = Channels {
        theta: 0.0,
        dtheta: 0.0,
        q: 0.0,
        dq: 0.0,
        sigma: 0.0,
        dsigma: 0.0,
    };
    let (d_theta, d_q) = (TAU / 2f64.powi(14) / 100.0, TAU / 2f64.powi(17));
    SimConfig {
        noise: Some(SensorNoise {
            std: Channels {
                theta: 0.5 * d_theta,
                q: 0.5 * d_q,
                dtheta: 1e-3,
                dq: 5e-3,
                ..z
            },
            quantization: Channels {
                theta: d_theta,
                q: d_q,
                ..z
            },
            seed,
        }),
        ..SimConfig::with_duration(duration)
    }
}

fn sigma_at(robot: &Robot, frac: f64) -> Vec<f64> {
    let (lo, hi) = robot.transmissions()[0].joint().element().sigma_range();
    vec![lo + frac * (hi - lo); robot.n()]
}

fn rest(robot: &Robot, q: &[f64], s: &[f64]) -> RobotScenario {
    let n = robot.n();
    let mut g = vec![0.0; n];
    gravity_torque(
        robot.rigid(),
        &mut RigidBodyData::new(robot.rigid()),
        q,
        &mut g,
    )
    .unwrap();
    let mut sc = RobotScenario::hold(q, s);
    for i in 0..n {
        let e = robot.transmissions()[i].joint().element();
        sc.initial[i] = q[i] + deflection_for_torque(e, g[i], s[i]).unwrap();
    }
    sc
}

fn pd(robot: &Robot, s: &[f64]) -> RobotMotorPd {
    let n = robot.n();
    RobotMotorPd::new(robot, &vec![2000.0; n], &vec![50.0; n], s).unwrap()
}

type Bed = ObservedController<RobotDelayed<RobotMotorPd>>;

/// The test bed moving 0.6 rad in `move_time` s from t = 1 s at `preset`, its threshold
/// calibrated on its own collision-free run.
fn bed(move_time: f64, preset: f64, duration: f64) -> (Robot, RobotScenario, Bed) {
    let tmax = catalog::vs_joint().unwrap().tau_theta_max();
    let nominal = one_link(0.25, ModelKind::Reduced, Dissipation::default());
    let plant = one_link(0.275, ModelKind::Full, friction(tmax));
    let s = sigma_at(&plant, preset);
    let mut sc = rest(&nominal, &[0.2], &s);
    sc.references[0] = Reference::SmoothStep {
        q0: 0.2,
        q1: -0.4,
        t0: 1.0,
        duration: move_time,
    };
    let settings = ObserverSettings {
        gain: vec![ObserverSettings::DEFAULT_GAIN],
        threshold: vec![1.0],
        band: None,
        reaction: Reaction::None,
    };
    let inner = RobotDelayed::new(pd(&plant, &s), 1, 1).unwrap();
    let mut c = ObservedController::new(&nominal, inner, &settings, 0).unwrap();
    let seed = 7 + (move_time * 1000.0) as u64 + (preset * 10.0) as u64;
    c.calibrate(
        &plant,
        &mut RobotData::new(&plant),
        &sc,
        &config(seed, duration),
    )
    .unwrap();
    (plant, sc, c)
}

fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Rectangular 20 ms pulses of `amplitude` (random sign, random start in [1.1, 1.8] s,
/// during the 1 s move) over `runs` seeds: (detected fraction, delays of the detected).
fn impacts(amplitude: f64, runs: u64) -> (f64, Vec<f64>) {
    let (plant, sc, mut c) = bed(1.0, 1.0, 2.2);
    let mut data = RobotData::new(&plant);
    let mut u = lcg(amplitude.to_bits());
    let mut delays = Vec::new();
    for run in 0..runs {
        let t0 = 1.1 + 0.7 * u();
        let sign = if u() < 0.5 { -1.0 } else { 1.0 };
        let mut s = sc.clone();
        s.disturbances[0] = ExternalTorque::Pulse {
            amplitude: sign * amplitude,
            t0,
            duration: 0.02,
            shape: PulseShape::Rectangular,
        };
        simulate_robot(&plant, &mut data, &mut c, &s, &config(1000 + run, 2.2)).unwrap();
        if let Some(d) = c.detection() {
            if d.t >= t0 && d.sign == sign {
                delays.push(d.t - t0);
            }
        }
    }
    (delays.len() as f64 / runs as f64, delays)
}

/// Collision-free hours: detections over `runs` x 10 s per case.
fn false_positives(runs: u64) -> (usize, f64) {
    let mut total = 0;
    let mut seconds = 0.0;
    for move_time in [0.4, 1.0, 2.5] {
        for preset in [0.3, 1.0] {
            let (plant, sc, mut c) = bed(move_time, preset, 10.0);
            let mut data = RobotData::new(&plant);
            for run in 0..runs {
                simulate_robot(&plant, &mut data, &mut c, &sc, &config(50_000 + run, 10.0))
                    .unwrap();
                total += usize::from(c.detection().is_some());
                seconds += 10.0;
            }
        }
    }
    (total, seconds)
}

/// planar_2r (horizontal, no gravity) moving joint 1 to 0.35 rad through a wall at 0.25.
fn wall(reaction: Reaction, gravity: bool) -> (RobotResult, Option<f64>) {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../python/varistiff/data/robots/planar_2r.urdf"
    );
    let mut rigid = RigidBodyModel::from_urdf_file(path).unwrap();
    if !gravity {
        rigid = rigid.with_gravity([0.0; 3]);
    }
    let robot = Robot::new(
        rigid,
        vec![catalog::vs_joint().unwrap(); 2],
        PlantParams::new(ModelKind::Reduced),
    )
    .unwrap();
    let s = sigma_at(&robot, 1.0);
    let mut sc = rest(&robot, &[0.0, 0.0], &s);
    sc.references[0] = Reference::SmoothStep {
        q0: 0.0,
        q1: 0.35,
        t0: 0.0,
        duration: 0.5,
    };
    sc.disturbances[0] = ExternalTorque::Wall {
        q_wall: 0.25,
        stiffness: 5e3,
        damping: 20.0,
        blend: 1e-3,
        side: 1.0,
    };
    let settings = ObserverSettings {
        gain: vec![50.0; 2],
        threshold: vec![3.0; 2],
        band: None,
        reaction,
    };
    let mut c = ObservedController::new(&robot, pd(&robot, &s), &settings, 0).unwrap();
    let out = simulate_robot(
        &robot,
        &mut RobotData::new(&robot),
        &mut c,
        &sc,
        &SimConfig::with_duration(1.5),
    )
    .unwrap();
    (out, c.detection().map(|d| d.t))
}

fn peak_from(out: &RobotResult, name: &str, from: f64) -> f64 {
    let t = out.signal("t").unwrap();
    t.iter()
        .zip(out.signal(name).unwrap())
        .filter(|(t, _)| **t >= from)
        .fold(0.0f64, |m, (_, v)| m.max(v.abs()))
}

fn main() {
    println!(
        "# test-bed joint, K_O = {} 1/s, auto threshold",
        ObserverSettings::DEFAULT_GAIN
    );
    for amplitude in [1.0, 2.0, 3.0, 5.0, 10.0, 20.0] {
        let (rate, mut d) = impacts(amplitude, 100);
        d.sort_by(f64::total_cmp);
        let med = d.get(d.len() / 2).copied().unwrap_or(f64::NAN);
        let worst = d.last().copied().unwrap_or(f64::NAN);
        println!(
            "impact {amplitude:5.1} N m x 20 ms: detected {:5.1} %, delay median {:.1} ms, worst {:.1} ms",
            100.0 * rate,
            1e3 * med,
            1e3 * worst
        );
    }
    let (fp, seconds) = false_positives(60);
    println!(
        "false positives: {fp} in {:.0} s of collision-free motion ({:.1} per hour)",
        seconds,
        fp as f64 * 3600.0 / seconds
    );
    println!("# planar_2r into a wall at 0.25 rad (motor PD target 0.35 rad), threshold 3 N m");
    for (reaction, gravity) in [
        (Reaction::None, false),
        (Reaction::Stiffness, false),
        (Reaction::Float, false),
        (Reaction::Retract { distance: 0.1 }, false),
        (Reaction::None, true),
        (Reaction::Stiffness, true),
        (Reaction::Float, true),
        (Reaction::Retract { distance: 0.1 }, true),
    ] {
        let (out, t) = wall(reaction, gravity);
        let td = t.unwrap_or(f64::NAN);
        let q = out.signal("q_1").unwrap();
        let tt = out.signal("t").unwrap();
        let k = tt.iter().position(|&x| x >= td).unwrap_or(0);
        let excursion = q[k..].iter().fold(0.0f64, |m, v| m.max((v - q[k]).abs()));
        println!(
            "{:9} gravity {:5}: detected at {:.3} s, peak |tau_1| after detection {:.1} N m, from +50 ms {:.1} N m, over the last 0.5 s {:.1} N m, link excursion {:.3} rad, final q_1 {:.3} rad",
            reaction.name(),
            gravity,
            td,
            peak_from(&out, "tau_1", td),
            peak_from(&out, "tau_1", td + 0.05),
            peak_from(&out, "tau_1", 1.0),
            excursion,
            q.last().unwrap()
        );
    }
}
