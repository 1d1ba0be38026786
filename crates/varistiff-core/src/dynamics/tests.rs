//! Physics tests of the plant: M(x) symmetric positive definite, c(x, xdot) and dV/dx
//! against finite differences of the Lagrangian (Euler-Lagrange residual), saturation and
//! typed errors.

use super::*;
use crate::catalog;
use crate::error::VsaError;
use proptest::prelude::*;

fn servo() -> Adjuster {
    Adjuster::PdServo {
        kp: 50.0,
        kd: 2.0,
        tau_max: 1e3,
        load_compensation: false,
    }
}

/// VS joint, full model, PD-servo adjuster, gravity, and a roller inertia J_r scaled up
/// 1000x so that the centrifugal terms are a large part of the Euler-Lagrange balance.
fn vs_full_servo() -> Plant {
    let p = PlantParams {
        adjuster: servo(),
        gravity: Gravity::pendulum(1.5, 0.4, 9.81).unwrap(),
        ..PlantParams::new(ModelKind::Full)
    };
    let vs = catalog::vs_joint().unwrap();
    let mut inr = *vs.inertias();
    inr.j_r *= 1000.0;
    Plant::new(vs.with_inertias(inr).unwrap(), p).unwrap()
}

/// Lagrangian L = T - V of the plant, from its energy function.
fn lagrangian(plant: &Plant, x: [f64; 3], v: [f64; 3]) -> f64 {
    let s = State {
        theta: x[0],
        q: x[1],
        sigma: x[2],
        dtheta: v[0],
        dq: v[1],
        dsigma: v[2],
    };
    let e = plant.energy(&s);
    e.kinetic - e.potential
}

/// Euler-Lagrange residual d/dt dL/dv - dL/dx - u along the plant's own acceleration,
/// everything by central finite differences of L.
fn el_residual(plant: &Plant, s: &State, inputs: &Inputs) -> [f64; 3] {
    let d = plant.derivative(s, inputs).unwrap();
    let x = [s.theta, s.q, s.sigma];
    let v = [s.dtheta, s.dq, s.dsigma];
    let a = [d.ddtheta, d.ddq, d.ddsigma];
    let h = 1e-5;
    let p = |x: [f64; 3], v: [f64; 3], i: usize| {
        let mut vp = v;
        let mut vm = v;
        vp[i] += h;
        vm[i] -= h;
        (lagrangian(plant, x, vp) - lagrangian(plant, x, vm)) / (2.0 * h)
    };
    let mut res = [0.0; 3];
    let u = [d.tau_m, inputs.tau_ext, d.tau_sigma];
    for i in 0..3 {
        let k = 1e-4;
        let mut xp = x;
        let mut xm = x;
        let mut vp = v;
        let mut vm = v;
        for j in 0..3 {
            xp[j] += k * v[j];
            xm[j] -= k * v[j];
            vp[j] += k * a[j];
            vm[j] -= k * a[j];
        }
        let dpdt = (p(xp, vp, i) - p(xm, vm, i)) / (2.0 * k);
        let mut xq = x;
        let mut xr = x;
        xq[i] += h;
        xr[i] -= h;
        let dldx = (lagrangian(plant, xq, v) - lagrangian(plant, xr, v)) / (2.0 * h);
        res[i] = dpdt - dldx - u[i];
    }
    res
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn mass_matrix_is_symmetric_positive_definite(
        phi in -0.2f64..0.2, q in -3.0f64..3.0, sigma in 0.001f64..0.02,
    ) {
        let plant = vs_full_servo();
        let m = plant.mass_matrix(&State::at_rest(q + phi, q, sigma));
        prop_assert_eq!(m, m.transpose());
        prop_assert!(m.cholesky().is_some());
    }

    #[test]
    fn euler_lagrange_residual_vanishes_vs_joint(
        // strictly inside phi_max = 0.2: the finite differences below step phi by up to
        // 1e-4 |v| ~ 1e-3, and the Lagrangian has a kink at the end stop
        phi in -0.19f64..0.19, q in -2.0f64..2.0, sigma in 0.002f64..0.018,
        dth in -5.0f64..5.0, dq in -5.0f64..5.0, ds in -0.05f64..0.05,
        tau in -20.0f64..20.0, text in -5.0f64..5.0, sd in 0.001f64..0.02,
    ) {
        let plant = vs_full_servo();
        let s = State { theta: q + phi, q, sigma, dtheta: dth, dq, dsigma: ds };
        let inputs = Inputs { tau_theta: tau, sigma_d: sd, tau_ext: text };
        let r = el_residual(&plant, &s, &inputs);
        // scale: the largest generalized force in the balance
        let d = plant.derivative(&s, &inputs).unwrap();
        let scale = 1.0 + d.tau_m.abs() + plant.potential_gradient(&s).abs().max();
        for ri in r {
            prop_assert!(ri.abs() < 1e-5 * scale, "residual {:?}", r);
        }
    }

    #[test]
    fn potential_gradient_matches_finite_differences(
        phi in -0.3f64..0.3, q in -2.0f64..2.0, sigma in 0.0f64..0.3,
    ) {
        let p = PlantParams {
            gravity: Gravity::pendulum(2.0, 0.3, 9.81).unwrap(),
            ..PlantParams::new(ModelKind::Full)
        };
        let plant = Plant::new(catalog::qa_joint().unwrap(), p).unwrap();
        let s = State::at_rest(q + phi, q, sigma);
        let g = plant.potential_gradient(&s);
        let h = 1e-6;
        let v = |th: f64, qq: f64, sg: f64| plant.energy(&State::at_rest(th, qq, sg)).potential;
        let fd = [
            (v(s.theta + h, q, sigma) - v(s.theta - h, q, sigma)) / (2.0 * h),
            (v(s.theta, q + h, sigma) - v(s.theta, q - h, sigma)) / (2.0 * h),
            (v(s.theta, q, sigma + h) - v(s.theta, q, sigma - h)) / (2.0 * h),
        ];
        for i in 0..3 {
            prop_assert!((fd[i] - g[i]).abs() < 1e-5 * (1.0 + g[i].abs()), "{i}: {} vs {}", fd[i], g[i]);
        }
    }
}

#[test]
fn coriolis_matches_lagrangian_for_cam_roller() {
    // The cam-roller is the only element with j_r != 0: c must be non-zero and match the
    // Euler-Lagrange residual test above; here check its explicit form.
    let plant = vs_full_servo();
    let s = State {
        theta: 0.15,
        q: 0.0,
        sigma: 0.01,
        dtheta: 3.0,
        dq: -1.0,
        dsigma: 0.0,
    };
    let c = plant.coriolis(&s);
    let sp = plant.spring(&s);
    let jr = plant.joint().inertias().j_r;
    let expect = jr * sp.element.j_r * sp.element.dj_r_dphi * 16.0;
    assert!(expect > 0.0);
    assert!((c[0] - expect).abs() < 1e-12 * expect);
    assert_eq!(c[0], -c[1]);
    assert_eq!(c[2], 0.0);
    // Reduced model and QA joint: no centrifugal terms.
    let qa = Plant::full(catalog::qa_joint().unwrap()).unwrap();
    assert_eq!(qa.coriolis(&s).norm(), 0.0);
}

#[test]
fn reduced_model_is_eq_6_with_gravity_on_the_left() {
    let p = PlantParams {
        gravity: Gravity::pendulum(2.0, 0.5, 9.81).unwrap(),
        ..PlantParams::new(ModelKind::Reduced)
    };
    let plant = Plant::new(catalog::qa_joint().unwrap(), p).unwrap();
    let inr = *plant.joint().inertias();
    let s = State::at_rest(0.6, 0.5, 0.1);
    let inputs = Inputs {
        tau_theta: 3.0,
        sigma_d: 0.1,
        tau_ext: 0.7,
    };
    let d = plant.derivative(&s, &inputs).unwrap();
    let tau = plant.joint().element().eval(0.1, 0.1).tau;
    let g = 2.0 * 0.5 * 9.81 * 0.5f64.sin();
    assert!((inr.j_theta * d.ddtheta + tau - 3.0).abs() < 1e-12);
    assert!((inr.j_q * d.ddq + g - tau - 0.7).abs() < 1e-12);
}

#[test]
fn motor_torque_saturates_at_the_limit() {
    let plant = Plant::reduced(catalog::sea().unwrap()).unwrap();
    let lim = plant.joint().tau_theta_max();
    let d = plant
        .derivative(
            &State::default(),
            &Inputs {
                tau_theta: 10.0 * lim,
                ..Inputs::default()
            },
        )
        .unwrap();
    assert_eq!(d.tau_m, lim);
    assert!((d.ddtheta - lim / plant.joint().inertias().j_theta).abs() < 1e-12);
}

#[test]
fn end_stop_engages_beyond_phi_max_and_elastic_torque_is_clamped() {
    let plant = Plant::reduced(catalog::sea().unwrap()).unwrap();
    let m = plant.joint().element().phi_max(0.0);
    let s = State::at_rest(m + 0.01, 0.0, 0.0);
    let sp = plant.spring(&s);
    assert!(sp.stop.engaged);
    assert_eq!(sp.element.tau, plant.joint().element().eval(m, 0.0).tau);
    assert!((sp.stop.tau - plant.end_stop().stiffness * 0.01).abs() < 1e-9);
}

#[test]
fn bad_inputs_are_typed_errors() {
    let vs = catalog::vs_joint().unwrap();
    // PD servo on the reduced model
    let p = PlantParams {
        adjuster: servo(),
        ..PlantParams::new(ModelKind::Reduced)
    };
    assert!(matches!(
        Plant::new(vs.clone(), p),
        Err(VsaError::Invalid {
            name: "adjuster",
            ..
        })
    ));
    // PD servo with J_sigma = 0
    let mut inr = *vs.inertias();
    inr.j_sigma = 0.0;
    let p = PlantParams {
        adjuster: servo(),
        ..PlantParams::new(ModelKind::Full)
    };
    assert!(matches!(
        Plant::new(vs.with_inertias(inr).unwrap(), p),
        Err(VsaError::Invalid {
            name: "J_sigma",
            ..
        })
    ));
    // bad gravity, dissipation, end stop
    let p = PlantParams {
        gravity: Gravity::Pendulum {
            m: -1.0,
            l: 1.0,
            g: 9.81,
        },
        ..PlantParams::new(ModelKind::Full)
    };
    assert!(matches!(
        Plant::new(vs.clone(), p),
        Err(VsaError::Invalid { name: "m", .. })
    ));
    let p = PlantParams {
        dissipation: Dissipation {
            fc_q: f64::NAN,
            ..Dissipation::default()
        },
        ..PlantParams::new(ModelKind::Full)
    };
    assert!(matches!(
        Plant::new(vs.clone(), p),
        Err(VsaError::NonFinite { name: "fc_q", .. })
    ));
    let p = PlantParams {
        end_stop: Some(EndStop {
            stiffness: -1.0,
            damping: 0.0,
            blend: 1e-3,
        }),
        ..PlantParams::new(ModelKind::Full)
    };
    assert!(matches!(
        Plant::new(vs.clone(), p),
        Err(VsaError::NotPositive { .. })
    ));
    // non-finite inputs of the derivative
    let plant = Plant::full(vs).unwrap();
    for (inputs, name) in [
        (
            Inputs {
                tau_theta: f64::NAN,
                ..Inputs::default()
            },
            "tau_theta",
        ),
        (
            Inputs {
                sigma_d: f64::INFINITY,
                ..Inputs::default()
            },
            "sigma_d",
        ),
        (
            Inputs {
                tau_ext: f64::NAN,
                ..Inputs::default()
            },
            "tau_ext",
        ),
    ] {
        match plant.derivative(&State::at_rest(0.0, 0.0, 0.01), &inputs) {
            Err(VsaError::NonFinite { name: n, .. }) => assert_eq!(n, name),
            other => panic!("expected NonFinite {name}, got {other:?}"),
        }
    }
    // a non-finite state is reported, not propagated
    let s = State {
        dq: f64::NAN,
        ..State::at_rest(0.0, 0.0, 0.01)
    };
    assert!(matches!(
        plant.derivative(&s, &Inputs::default()),
        Err(VsaError::NonFinite { .. })
    ));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// The derivative solves the generic form (5) exactly:
    /// M a + c + dV/dx = [tau_m - F_theta - F_phi, tau_ext - F_q + F_phi, tau_sigma - F_sigma].
    #[test]
    fn derivative_solves_the_generic_form(
        phi in -0.25f64..0.25, q in -2.0f64..2.0, sigma in 0.002f64..0.018,
        dth in -5.0f64..5.0, dq in -5.0f64..5.0, ds in -0.05f64..0.05,
        tau in -80.0f64..80.0, text in -5.0f64..5.0, reduced in proptest::bool::ANY,
    ) {
        let params = PlantParams {
            adjuster: if reduced { Adjuster::default() } else { servo() },
            gravity: Gravity::pendulum(1.0, 0.3, 9.81).unwrap(),
            dissipation: Dissipation {
                d_phi: 0.3, tau_f_phi: 0.2, b_theta: 0.1, fc_theta: 0.4, b_q: 0.2, fc_q: 0.1,
                b_sigma: 0.5, v_s: 0.01,
            },
            ..PlantParams::new(if reduced { ModelKind::Reduced } else { ModelKind::Full })
        };
        let plant = Plant::new(catalog::vs_joint().unwrap(), params).unwrap();
        let s = State { theta: q + phi, q, sigma, dtheta: dth, dq, dsigma: ds };
        let inputs = Inputs { tau_theta: tau, sigma_d: 0.01, tau_ext: text };
        let d = plant.derivative(&s, &inputs).unwrap();
        let m = plant.mass_matrix(&s);
        let a = nalgebra::Vector3::new(d.ddtheta, d.ddq, d.ddsigma);
        let lhs = m * a + plant.coriolis(&s) + plant.potential_gradient(&s);
        let fr = plant.params().dissipation.torques(dth, dq, ds, plant.sigma_is_dynamic());
        let stop = plant.spring(&s).stop;
        // the end stop's damping part acts like F_phi
        let stop_damp = stop.tau - {
            let p = s.phi().abs() - plant.spring(&s).phi_max;
            if p > 0.0 { s.phi().signum() * plant.end_stop().stiffness * p } else { 0.0 }
        };
        let fphi = fr.phi + stop_damp;
        let rhs = nalgebra::Vector3::new(
            d.tau_m - fr.theta - fphi,
            text - fr.q + fphi,
            if plant.sigma_is_dynamic() { d.tau_sigma - fr.sigma } else { 0.0 },
        );
        let tol = 1e-9 * (1.0 + rhs.abs().max() + lhs.abs().max());
        for i in 0..2 {
            prop_assert!((lhs[i] - rhs[i]).abs() < tol, "{i}: {} vs {}", lhs[i], rhs[i]);
        }
        if plant.sigma_is_dynamic() {
            prop_assert!((lhs[2] - rhs[2]).abs() < tol);
        }
        prop_assert!(d.tau_m.abs() <= plant.joint().tau_theta_max());
    }
}

/// Plant of a catalog joint with every dissipation on, a damped end stop, gravity and a
/// moving adjuster: a PD servo on the full model when J_sigma > 0, else the kinematic law.
fn lossy_plant(joint: &crate::Joint, model: ModelKind) -> Plant {
    let inr = joint.inertias();
    let adjuster = if model == ModelKind::Full && inr.j_sigma > 0.0 {
        servo()
    } else {
        Adjuster::Kinematic {
            time_constant: 0.05,
            rate_max: f64::INFINITY,
        }
    };
    let el = joint.element();
    let (lo, _) = el.sigma_range();
    // loads scaled by the joint's own torque at its deflection limit
    let t = el.eval(el.phi_max(lo), lo).tau.abs();
    let p = PlantParams {
        model,
        adjuster,
        gravity: Gravity::pendulum(0.1 * t / 9.81, 1.0, 9.81).unwrap(),
        dissipation: Dissipation {
            d_phi: 0.01 * t,
            tau_f_phi: 0.02 * t,
            b_theta: 0.01 * t,
            fc_theta: 0.01 * t,
            b_q: 0.01 * t,
            fc_q: 0.01 * t,
            b_sigma: 0.01 * t,
            v_s: 0.05,
        },
        end_stop: None,
    };
    Plant::new(joint.clone(), p).unwrap()
}

/// Instantaneous power balance dE/dt = P_in - P_diss along the plant's own derivative,
/// with dE/dt by central differences of `Plant::energy`, for every catalog joint, full and
/// reduced, inside the deflection range and inside the end stop on both sides (below and
/// above the damping blend), with the adjuster moving. Inside the stop of the two-motor
/// joints phi_max(sigma) moves with sigma, so dV/dsigma must carry the limit's slope.
#[test]
fn power_balance_holds_pointwise_for_every_catalog_joint_also_in_the_stop() {
    for name in catalog::JOINT_NAMES {
        let joint = catalog::by_name(name).unwrap().unwrap();
        for model in [ModelKind::Full, ModelKind::Reduced] {
            let plant = lossy_plant(&joint, model);
            let el = joint.element();
            let (lo, hi) = el.sigma_range();
            let sigma = lo + 0.4 * (hi - lo);
            let m = el.phi_max(sigma);
            let pb = plant.end_stop().blend;
            for (phi, dphi) in [
                (0.5 * m, 0.3),
                (-0.7 * m, -0.2),
                (m + 0.3 * pb, 0.05),
                (m + 3.0 * pb, -0.02),
                (-(m + 0.5 * pb), -0.04),
                (-(m + 4.0 * pb), 0.03),
            ] {
                let q = 0.3;
                let s = State {
                    theta: q + phi,
                    q,
                    sigma,
                    dtheta: 0.4 + dphi,
                    dq: 0.4,
                    dsigma: 0.02 * (hi - lo),
                };
                let inputs = Inputs {
                    tau_theta: 0.1,
                    sigma_d: hi,
                    tau_ext: -0.05,
                };
                let d = plant.derivative(&s, &inputs).unwrap();
                let y = s.to_array();
                let dy = d.to_array();
                let eps = 1e-7;
                let e_at = |k: f64| {
                    let mut a = y;
                    for i in 0..6 {
                        a[i] += k * eps * dy[i];
                    }
                    let e = plant.energy(&State::from_array(&a));
                    e.kinetic + e.potential
                };
                let de_dt = (e_at(1.0) - e_at(-1.0)) / (2.0 * eps);
                let balance = d.power_in - d.power_diss;
                let sp = plant.spring(&s);
                let scale = d.power_in.abs()
                    + d.power_diss
                    + (sp.element.tau + sp.stop.tau).abs() * dphi.abs()
                    + sp.element.dv_dsigma.abs() * dy[2].abs()
                    + e_at(0.0).abs();
                assert!(
                    (de_dt - balance).abs() < 1e-6 * scale,
                    "{name} {model:?} phi {phi}: dE/dt {de_dt} vs P_in - P_diss {balance}"
                );
                assert!(d.power_diss >= 0.0);
            }
        }
    }
}

/// dV/dx of the generic form (5) equals the finite-difference gradient of the potential
/// for every catalog joint, also inside the end stop (where the two-motor joints' limit
/// moves with sigma).
#[test]
fn potential_gradient_matches_finite_differences_in_and_beyond_the_range() {
    for name in catalog::JOINT_NAMES {
        let joint = catalog::by_name(name).unwrap().unwrap();
        let plant = lossy_plant(&joint, ModelKind::Full);
        let el = joint.element();
        let (lo, hi) = el.sigma_range();
        let sigma = lo + 0.6 * (hi - lo);
        let m = el.phi_max(sigma);
        for phi in [0.3 * m, -0.8 * m, m + 2e-3, -(m + 5e-3)] {
            let q = -0.2;
            let s = State::at_rest(q + phi, q, sigma);
            let g = plant.potential_gradient(&s);
            let h = 1e-7;
            let v = |th: f64, qq: f64, sg: f64| plant.energy(&State::at_rest(th, qq, sg)).potential;
            let mut fd = [
                (v(s.theta + h, q, sigma) - v(s.theta - h, q, sigma)) / (2.0 * h),
                (v(s.theta, q + h, sigma) - v(s.theta, q - h, sigma)) / (2.0 * h),
                0.0,
            ];
            if hi > lo {
                fd[2] = (v(s.theta, q, sigma + h) - v(s.theta, q, sigma - h)) / (2.0 * h);
            }
            let scale = 1.0 + g.abs().max();
            for i in 0..3 {
                assert!(
                    (fd[i] - g[i]).abs() < 1e-6 * scale,
                    "{name} phi {phi} entry {i}: {} vs {}",
                    fd[i],
                    g[i]
                );
            }
        }
    }
}

/// M(x) of (4) is positive definite for every validated joint (J_theta, J_q > 0 and
/// J_phi = alpha^2 J_c + J_r j_r^2 >= 0 make the (theta, q) block diag(J_theta, J_q) plus
/// J_phi [[1, -1], [-1, 1]], a positive definite plus a semidefinite matrix). What the
/// public API can still produce are matrices that are not positive definite *in floating
/// point*; `Plant::new` must reject both kinds with the typed error naming "mass matrix".
#[test]
fn numerically_non_positive_definite_mass_matrix_is_rejected() {
    let sea = catalog::sea().unwrap();
    let tmax = sea.tau_theta_max();
    let joint_with =
        |inr: crate::Inertias| crate::Joint::new(sea.element().clone(), inr, tmax).unwrap();
    let is_mass_matrix_error = |r: crate::Result<Plant>| {
        matches!(
            r,
            Err(VsaError::Invalid {
                name: "mass matrix",
                ..
            })
        )
    };
    // 1. singular in floating point: gear ratio 1 (alpha = 1/2), J_c = 4, so J_phi = 1
    //    exactly, and J_theta = J_q = 1e-20 vanish against it in the rounding of
    //    J_theta + J_phi: M = [[1, -1], [-1, 1]] exactly, det 0 (the true det 2e-20 is lost).
    let tiny = crate::Inertias {
        j_theta: 1e-20,
        j_q: 1e-20,
        j_c: 4.0,
        j_r: 0.0,
        j_sigma: 0.0,
        gear_ratio: 1.0,
    };
    let j = joint_with(tiny);
    let m = {
        let p = Plant::reduced(j.clone()).unwrap();
        // the reduced model has no J_phi: diag(J_theta, J_q) is fine
        assert!(p
            .mass_matrix(&State::default())
            .fixed_view::<2, 2>(0, 0)
            .cholesky()
            .is_some());
        let a = 0.25 * tiny.j_c;
        nalgebra::Matrix2::new(tiny.j_theta + a, -a, -a, tiny.j_q + a)
    };
    assert_eq!(m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)], 0.0);
    assert!(is_mass_matrix_error(Plant::full(j)));
    // 2. overflow: J_theta + alpha^2 J_c beyond f64::MAX gives an infinite entry
    let huge = crate::Inertias {
        j_theta: f64::MAX,
        j_q: 1.0,
        j_c: f64::MAX,
        j_r: 0.0,
        j_sigma: 0.0,
        gear_ratio: 100.0,
    };
    assert!(is_mass_matrix_error(Plant::full(joint_with(huge))));
    // 3. the same joints with sane inertias pass
    let ok = crate::Inertias {
        j_theta: 1e-3,
        j_q: 1e-3,
        ..tiny
    };
    assert!(Plant::full(joint_with(ok)).is_ok());
    // 4. a negative inertia never reaches the plant: the joint rejects it first
    let neg = crate::Inertias { j_c: -1.0, ..ok };
    assert!(matches!(
        crate::Joint::new(sea.element().clone(), neg, tmax),
        Err(VsaError::Invalid { name: "J_c", .. })
    ));
}

proptest! {
    #[test]
    fn end_stop_engaged_is_the_spring_evaluations_flag(
        which in 0usize..5, frac in 0.0f64..1.0, over in -1.5f64..1.5, q in -1.0f64..1.0,
        dphi in -5.0f64..5.0,
    ) {
        let name = catalog::JOINT_NAMES[which % catalog::JOINT_NAMES.len()];
        let joint = catalog::by_name(name).unwrap().unwrap();
        let el = joint.element();
        let (lo, hi) = el.sigma_range();
        let sigma = lo + frac * (hi - lo);
        // deflections inside, at and beyond the limit on both sides
        let phi = over * el.phi_max(sigma);
        let s = State { dtheta: dphi, ..State::at_rest(q + phi, q, sigma) };
        let plant = Plant::reduced(joint.clone()).unwrap();
        prop_assert_eq!(plant.end_stop_engaged(&s), plant.spring(&s).stop.engaged);
        let edge = State::at_rest(q + el.phi_max(sigma), q, sigma);
        prop_assert_eq!(plant.end_stop_engaged(&edge), plant.spring(&edge).stop.engaged);
    }
}
