//! Fuzz-style properties over arbitrary f64 inputs (NaN, +-inf, huge, tiny, subnormal,
//! negative, plus the physically sensible ranges): the element constructors and
//! `checked_eval`, the preset inverses, the gain scheduler and the controller step never
//! panic, and every `Ok` output is finite (gains inside their bounds, torque command finite
//! and inside the motor limit); everything else is a typed `VsaError`.

use proptest::num::f64::ANY;
use proptest::prelude::*;
use varistiff_core::catalog;
use varistiff_core::control::{
    ControllerConfig, FeedForward, GainBounds, GainScheduler, Gravity, GravityCompensation,
    LinearPlant, MotorPd, PoleTargets, ScheduleOn, StateFeedbackController, StiffnessMode,
};
use varistiff_core::elastic::{
    Bavs, CamProfile, CamRollerSpring, ElasticEval, LinearSpring, QuasiAntagonistic,
    SinhAntagonistic,
};
use varistiff_core::{preset, Controller, ElasticElement, Gains, Joint, Measurement};
use varistiff_core::{ReferenceSample, VsaError};

/// Any f64, weighted towards the edge values and the sensible ranges.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => ANY,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(0.0),
        1 => Just(-0.0),
        1 => Just(f64::MAX),
        1 => Just(-f64::MAX),
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(5e-324),
        1 => Just(1e300),
        1 => Just(-1e-300),
        4 => -2.0..2.0f64,
        4 => 0.0..1e3f64,
        2 => -1e4..1e4f64,
    ]
}

/// A positive, mostly physical value with occasional extremes.
fn positive_ish() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 1e-3..1e3f64,
        1 => Just(f64::MIN_POSITIVE),
        1 => Just(1e300),
        1 => Just(1e-300),
        1 => wild(),
    ]
}

fn eval_finite(e: &ElasticEval) -> bool {
    [
        e.potential,
        e.tau,
        e.k_phi,
        e.dk_dphi,
        e.dtau_dsigma,
        e.dv_dsigma,
        e.j_r,
        e.dj_r_dphi,
    ]
    .iter()
    .all(|v| v.is_finite())
}

/// An element from arbitrary parameters (`None` when the constructor rejects them).
fn build_element(kind: u8, p: [f64; 6]) -> Option<ElasticElement> {
    match kind % 6 {
        0 => LinearSpring::new(p[0], p[1])
            .ok()
            .map(ElasticElement::Linear),
        1 => QuasiAntagonistic::new(p[0], p[1], p[2], p[3], p[4])
            .ok()
            .map(ElasticElement::QuasiAntagonistic),
        2 => SinhAntagonistic::new(p[0], p[1], p[2], p[3])
            .ok()
            .map(ElasticElement::SinhAntagonistic),
        3 => Bavs::new(p[0], p[1], p[2], p[3], p[4])
            .ok()
            .map(ElasticElement::Bavs),
        4 => {
            let prof = CamProfile::circular_groove(p[5], p[4]).ok()?;
            CamRollerSpring::new(p[0], prof, p[1], p[2], p[3])
                .ok()
                .map(ElasticElement::CamRoller)
        }
        _ => {
            let prof = CamProfile::polynomial([p[5], p[4].abs(), 0.0, 0.0]).ok()?;
            CamRollerSpring::new(p[0], prof, p[1], p[2], p[3])
                .ok()
                .map(ElasticElement::CamRoller)
        }
    }
}

/// The catalog joints, built once: their constructors check each element's stiffness on a
/// grid, which cost more than the properties drawn on them.
fn catalog_joints() -> &'static [Joint] {
    static JOINTS: std::sync::OnceLock<Vec<Joint>> = std::sync::OnceLock::new();
    JOINTS.get_or_init(|| {
        catalog::JOINT_NAMES
            .iter()
            .map(|n| catalog::by_name(n).unwrap().unwrap())
            .collect()
    })
}

/// The Ok outputs of the inverses are finite, in range and round-trip; errors are typed.
fn check_inverses(el: &ElasticElement, tau: f64, k: f64, sigma: f64) -> Result<(), TestCaseError> {
    let (lo, hi) = el.sigma_range();
    if let Ok(phi) = preset::deflection_for_torque(el, tau, sigma) {
        prop_assert!(phi.is_finite());
        prop_assert!(phi.abs() <= el.phi_max(sigma), "phi {phi}");
        let back = el.eval(phi, sigma).tau;
        let (t_lo, t_hi) = preset::torque_range_at_sigma(el, sigma).unwrap();
        prop_assert!(
            (back - tau).abs() <= 1e-6 * (1.0 + t_lo.abs().max(t_hi.abs())),
            "tau {tau} back {back}"
        );
    }
    match preset::stiffness_range_at_torque(el, tau) {
        Ok((kmin, kmax)) => {
            prop_assert!(kmin.is_finite() && kmax.is_finite() && kmin <= kmax);
            prop_assert!(kmin > 0.0, "kmin {kmin}");
        }
        Err(e) => prop_assert!(
            matches!(
                e,
                VsaError::NonFinite { .. } | VsaError::InfeasibleTorque { .. }
            ),
            "{e}"
        ),
    }
    if let Ok(p) = preset::solve_preset(el, tau, k) {
        prop_assert!(p.sigma.is_finite() && p.phi.is_finite());
        prop_assert!(p.sigma >= lo && p.sigma <= hi, "sigma {}", p.sigma);
        prop_assert!(p.phi.abs() <= el.phi_max(p.sigma), "phi {}", p.phi);
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 100_000, ..ProptestConfig::default() })]

    #[test]
    fn constructors_and_checked_eval(
        kind in 0u8..6,
        p in [positive_ish(), positive_ish(), positive_ish(), positive_ish(), positive_ish(), positive_ish()],
        raw in [wild(), wild()],
        frac in [0.0..=1.0f64, -1.0..=1.0f64],
    ) {
        let Some(el) = build_element(kind, p) else { return Ok(()); };
        // Arbitrary point: Ok means finite, else a typed error.
        if let Ok(e) = el.checked_eval(raw[0], raw[1]) {
            prop_assert!(eval_finite(&e), "{el:?} at {raw:?}: {e:?}");
        }
        // A point inside the ranges.
        let (lo, hi) = el.sigma_range();
        let sigma = (lo + frac[0] * (hi - lo)).clamp(lo, hi);
        let phi = frac[1] * el.phi_max(sigma);
        if let Ok(e) = el.checked_eval(phi, sigma) {
            prop_assert!(eval_finite(&e), "{el:?} at ({phi}, {sigma}): {e:?}");
            prop_assert!(e.k_phi > 0.0, "{el:?} at ({phi}, {sigma}): k_phi {}", e.k_phi);
        }
    }

    #[test]
    fn inverses_on_catalog_elements(
        j in 0usize..5,
        tau in wild(),
        k in wild(),
        sigma in wild(),
        frac in 0.0..=1.0f64,
    ) {
        let joint = &catalog_joints()[j];
        let el = joint.element();
        check_inverses(el, tau, k, sigma)?;
        // In-range sigma and a torque inside the limits.
        let (lo, hi) = el.sigma_range();
        let s = (lo + frac * (hi - lo)).clamp(lo, hi);
        let (t_lo, t_hi) = preset::torque_range_at_sigma(el, s).unwrap();
        let t = t_lo + frac * (t_hi - t_lo);
        prop_assert!(preset::deflection_for_torque(el, t, s).is_ok());
        check_inverses(el, t, k, s)?;
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, ..ProptestConfig::default() })]

    #[test]
    fn inverses_on_arbitrary_elements(
        kind in 0u8..6,
        p in [positive_ish(), positive_ish(), positive_ish(), positive_ish(), positive_ish(), positive_ish()],
        tau in wild(),
        k in wild(),
        frac in 0.0..=1.0f64,
    ) {
        let Some(el) = build_element(kind, p) else { return Ok(()); };
        let (lo, hi) = el.sigma_range();
        let s = (lo + frac * (hi - lo)).clamp(lo, hi);
        check_inverses(&el, tau, k, s)?;
    }

    #[test]
    fn scheduler_outputs_are_finite_and_inside_the_bounds(
        plant in [positive_ish(), positive_ish(), positive_ish()],
        dg in wild(),
        damp in wild(),
        lo in [wild(), wild(), wild(), wild()],
        span in [wild(), wild(), wild(), wild()],
        k_tot in wild(),
        warm in [wild(), wild(), wild(), wild()],
    ) {
        let Ok(plant) = LinearPlant::with_damping(plant[0], plant[1], plant[2], dg, damp.abs()) else {
            return Ok(());
        };
        let min = Gains { kp: lo[0], kd: lo[1], kt: lo[2], ks: lo[3] };
        let max = Gains {
            kp: lo[0] + span[0].abs(),
            kd: lo[1] + span[1].abs(),
            kt: lo[2] + span[2].abs(),
            ks: lo[3] + span[3].abs(),
        };
        let bounds = GainBounds::new(min, max).unwrap_or_default();
        let mut s = GainScheduler::new(bounds, PoleTargets::default(), 40).unwrap();
        s.set_warm_start(Gains { kp: warm[0], kd: warm[1], kt: warm[2], ks: warm[3] });
        for _ in 0..2 {
            let outs = [
                Some(s.schedule(&plant)),
                Some(s.schedule_with_stiffness(&plant, k_tot)),
            ];
            for o in outs.into_iter().flatten() {
                match o {
                    Ok(o) => {
                        let g = o.gains;
                        prop_assert!(bounds.contains(&g), "{g:?} outside {bounds:?}");
                        prop_assert!(o.damping.iter().all(|x| x.is_finite() && x.abs() <= 1.0));
                        prop_assert!(o.cost.is_finite() && o.cost >= 0.0, "cost {}", o.cost);
                        prop_assert!(o.poles.iter().all(|p| p.re.is_finite() && p.im.is_finite()));
                    }
                    Err(e) => prop_assert_eq!(e.parameter(), "k_tot"),
                }
            }
        }
    }

    #[test]
    fn controller_step_never_panics_and_commands_finite_saturated_torque(
        j in 0usize..5,
        mode in 0u8..6,
        m in [wild(), wild(), wild(), wild(), wild()],
        r in [wild(), wild(), wild(), wild(), wild()],
        scale in prop_oneof![Just(0.0), Just(1e-3), Just(1.0), Just(1e3)],
        mgl in prop_oneof![Just(0.0), Just(1.0), -50.0..50.0f64],
        frac in 0.0..=1.0f64,
    ) {
        let joint = catalog_joints()[j].clone();
        let el = joint.element().clone();
        let (lo, hi) = el.sigma_range();
        let sigma = (lo + frac * (hi - lo)).clamp(lo, hi);
        let grav = Gravity::new(mgl).unwrap();
        let mut cfg = ControllerConfig::fixed_preset(sigma);
        match mode {
            1 => cfg.feed_forward = FeedForward::None,
            2 => { cfg.gravity = GravityCompensation::Online; cfg.schedule_on = ScheduleOn::Nominal; }
            3 | 4 => {
                let k0 = el.eval(0.0, sigma).k_phi;
                cfg.stiffness = StiffnessMode::TotalStiffness { k_tot: 0.3 * k0, mech_ratio: 2.0 };
                if mode == 4 { cfg.feed_forward = FeedForward::None; }
            }
            _ => {}
        }
        // Mostly sensible measurements (scaled), with arbitrary outliers.
        let meas = Measurement {
            t: 0.0,
            theta: scale * m[0],
            dtheta: m[1],
            q: scale * m[2],
            dq: m[3],
            sigma: if m[4].is_finite() { sigma + 1e-3 * m[4] } else { m[4] },
            dsigma: 0.0,
        };
        let refr = ReferenceSample { q: scale * r[0], dq: r[1], ddq: r[2], d3q: r[3], d4q: r[4] };
        let tmax = joint.tau_theta_max();
        if let Ok(mut c) = StateFeedbackController::new(joint.clone(), grav, GainScheduler::default(), cfg) {
            for _ in 0..2 {
                if let Ok(cmd) = c.step(&meas, &refr) {
                    prop_assert!(cmd.tau_theta.is_finite() && cmd.tau_theta.abs() <= tmax, "{cmd:?}");
                    prop_assert!(cmd.sigma_d >= lo && cmd.sigma_d <= hi, "{cmd:?}");
                    prop_assert!(cmd.theta_d.is_finite() && cmd.tau_d.is_finite(), "{cmd:?}");
                    let g = cmd.gains;
                    prop_assert!(GainBounds::default().contains(&g), "{g:?}");
                }
            }
        }
        let mut pd = MotorPd::new(joint, grav, 2000.0, 50.0, sigma).unwrap();
        if let Ok(cmd) = pd.step(&meas, &refr) {
            prop_assert!(cmd.tau_theta.is_finite() && cmd.tau_theta.abs() <= tmax, "{cmd:?}");
            prop_assert!(cmd.theta_d.is_finite(), "{cmd:?}");
        }
    }
}

/// Regressions found by the properties and the fuzzers (each failed before its fix).
#[test]
fn regressions_found_by_fuzzing() {
    // Newton stalled on the cancellation in sinh(a(phi+s)) + sinh(a(phi-s)) for a tiny torque.
    let qb = catalog::qbmove().unwrap();
    let el = qb.element();
    let (_, hi) = el.sigma_range();
    let phi = preset::deflection_for_torque(el, f64::MIN_POSITIVE, 0.5 * hi).unwrap();
    assert!(phi.abs() < 1e-300, "phi {phi}");
    assert!(preset::stiffness_range_at_torque(el, f64::MIN_POSITIVE).is_ok());
    // Torques in the subnormal range (residual cannot be resolved below a subnormal unit).
    let tiny = ElasticElement::SinhAntagonistic(
        SinhAntagonistic::new(261.7, 1.18e-299, 5e-324, 4.44e-13).unwrap(),
    );
    assert!(preset::stiffness_range_at_torque(&tiny, 5e-324).is_ok());
    // QA stiffness range: the squares in sqrt(b^2 tau^2 + z^2) underflowed to k = 0.
    let qa = ElasticElement::QuasiAntagonistic(
        QuasiAntagonistic::new(604.2, 1e-300, 1e-300, 1e-3, 1e300).unwrap(),
    );
    let (kmin, _) = preset::stiffness_range_at_torque(&qa, -1e-300).unwrap();
    assert!(kmin > 0.0);
    // Parameters whose model overflows inside the ranges are rejected at construction
    // (the BAVS potential used to round to 0 at the corners and overflow in between).
    assert!(matches!(
        Bavs::new(5e-324, 4.49e185, 5e-324, 5e-324, f64::MAX),
        Err(VsaError::Invalid {
            name: "parameters",
            ..
        })
    ));
    assert!(matches!(
        QuasiAntagonistic::new(1e-3, 1e-3, 1e-3, 1e300, 1e-300),
        Err(VsaError::Invalid {
            name: "parameters",
            ..
        })
    ));
    assert!(LinearSpring::new(1e300, 1e300).is_err());
}
