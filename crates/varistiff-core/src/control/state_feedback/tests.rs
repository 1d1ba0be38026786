//! The deflection memo of `step` must not change any command: compared bit for bit with a
//! controller whose memo is cleared before every step.

use super::*;
use crate::catalog;
use crate::sim::Reference;

fn commands_with_and_without_memo(joint: Joint, config: ControllerConfig) {
    let mut with = StateFeedbackController::new(
        joint.clone(),
        Gravity::none(),
        GainScheduler::default(),
        config,
    )
    .unwrap();
    let mut without = with.clone();
    let sigma = match config.stiffness {
        StiffnessMode::FixedPreset { sigma } => sigma,
        StiffnessMode::TotalStiffness { .. } => joint.element().sigma_stiffest(),
    };
    // at rest, then a smooth step (every tau_d new), then at rest again
    let reference = Reference::SmoothStep {
        q0: 0.0,
        q1: 0.005,
        t0: 0.01,
        duration: 0.03,
    };
    let mut hits = 0;
    for k in 0..50 {
        let t = k as f64 * 1e-3;
        let r = reference.sample(t);
        let m = Measurement {
            t,
            theta: r.q + 1e-3 * (k as f64).sin(),
            dtheta: r.dq,
            q: r.q,
            dq: r.dq,
            sigma,
            dsigma: 0.0,
        };
        let memo_before = with.deflection_memo;
        without.deflection_memo = None;
        let a = with.step(&m, &r).unwrap();
        let b = without.step(&m, &r).unwrap();
        assert_eq!(a, b, "step {k}");
        if memo_before.is_some() && memo_before == with.deflection_memo {
            hits += 1;
        }
    }
    // the memo was used (the rest phases repeat tau_d) and reset clears it
    assert!(hits >= 15, "{hits} hits");
    with.reset();
    assert!(with.deflection_memo.is_none());
}

#[test]
fn deflection_memo_gives_identical_commands() {
    for name in ["vs_joint", "qa_joint"] {
        let joint = catalog::by_name(name).unwrap().unwrap();
        let sigma = joint.element().sigma_stiffest();
        commands_with_and_without_memo(joint.clone(), ControllerConfig::fixed_preset(sigma));
        let k0 = joint.element().eval(0.0, sigma).k_phi;
        let config = ControllerConfig {
            stiffness: StiffnessMode::TotalStiffness {
                k_tot: 0.3 * k0,
                mech_ratio: 2.0,
            },
            ..ControllerConfig::fixed_preset(sigma)
        };
        commands_with_and_without_memo(joint, config);
    }
}

/// The start table of the bounded scheduler: built for a bounded budget only, its grid
/// covers the stiffness at the joint's presets and the gravity model's range, and reset
/// keeps it (the cold steps after a reset start from it).
#[test]
fn start_table_built_for_the_bounded_budget_and_kept_by_reset() {
    use crate::control::{Budget, GainBounds, PoleTargets};
    let joint = catalog::by_name("vs_joint").unwrap().unwrap();
    let sigma = joint.element().sigma_from_fraction(0.1).unwrap();
    let k0 = joint.element().eval(0.0, sigma).k_phi;
    let mut hi = GainBounds::default().max();
    hi.kd = 1.0;
    let bounds = GainBounds::new(GainBounds::default().min(), hi).unwrap();
    let make = |budget| {
        let s = GainScheduler::new(bounds, PoleTargets::default(), 40)
            .unwrap()
            .with_budget(budget)
            .unwrap();
        let cfg = ControllerConfig::fixed_preset(sigma);
        StateFeedbackController::new(joint.clone(), Gravity::new(3.0).unwrap(), s, cfg)
            .unwrap()
            .with_start_table()
            .unwrap()
    };
    assert!(make(Budget::Unbounded).scheduler().start_table().is_none());
    let mut c = make(Budget::Evaluations(48));
    let table = c.scheduler().start_table().unwrap().clone();
    let grid = *table.grid();
    assert!(
        grid.k_phi.0 <= k0 && k0 <= grid.k_phi.1,
        "{k0} outside {:?}",
        grid.k_phi
    );
    assert_eq!(grid.dg_dq, (-3.0, 3.0));
    assert!(grid.n_k * grid.n_g <= START_TABLE_MAX_NODES);
    let m = Measurement {
        t: 0.0,
        theta: 0.01,
        dtheta: 0.0,
        q: 0.0,
        dq: 0.0,
        sigma,
        dsigma: 0.0,
    };
    let r = ReferenceSample {
        q: 0.1,
        ..Default::default()
    };
    let first = c.step(&m, &r).unwrap();
    assert!(bounds.contains(&first.gains));
    c.reset();
    assert_eq!(c.scheduler().start_table(), Some(&table));
    // the cold step after the reset is the first step again, bit for bit
    assert_eq!(c.step(&m, &r).unwrap(), first);
}
