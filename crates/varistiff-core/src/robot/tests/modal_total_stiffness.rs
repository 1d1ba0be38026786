//! The modal design in total-stiffness mode (`modal_total_stiffness`, docs/control.md
//! Sec. 8): the static stiffness of the linearised coupled loop, computed from its state
//! matrix, is the design's T^-T diag([T' K_tot T]_ii) T^-1 (and how far that is from K_tot),
//! the damping, a constant external torque on arm7, and the rest at q_d.

use super::fixtures::{arm7, arm7_k_tot, arm7_q_d, full, lcg, robot};
use super::*;
use crate::control::GravityCompensation;
use crate::sim::SimConfig;
use crate::VsaError;
use nalgebra::DMatrix;

/// The modal controller in total-stiffness mode at rest at `q` (its adjusters at their own
/// sigma_d: two design passes), or None where the springs cannot hold the arm.
fn modal_total_at(
    robot: &Robot,
    gravity: GravityCompensation,
    q: &[f64],
    k_tot: &[f64],
    mech_ratio: f64,
) -> Option<(RobotStateFeedback, CoupledLoop)> {
    let n = robot.n();
    let mut sigma: Vec<f64> = robot
        .transmissions()
        .iter()
        .map(|p| p.joint().element().sigma_stiffest())
        .collect();
    let config = RobotFeedbackConfig {
        structure: GainStructure::Modal,
        gravity,
        ..RobotFeedbackConfig::default()
    };
    let mut c = RobotStateFeedback::new(
        robot,
        modal_scheduler().unwrap(),
        RobotGainPolicy::Scheduled,
        config,
        &sigma,
    )
    .unwrap()
    .with_total_stiffness(k_tot, mech_ratio)
    .unwrap();
    let mut lin = None;
    for _ in 0..2 {
        match design_at(&mut c, &q[..n], &sigma) {
            Ok(l) => lin = Some(l),
            Err(VsaError::InfeasibleTorque { .. }) => return None,
            Err(e) => panic!("{e}"),
        }
        sigma = c.sigma_d().to_vec();
    }
    Some((c, lin.unwrap()))
}

/// dq / dtau_ext of the linearised loop at rest, from its state matrix (independent of the
/// design): A x + [0; 0; 0; M^-1] tau_ext = 0.
fn static_stiffness(lin: &CoupledLoop) -> DMatrix<f64> {
    let n = lin.mass.nrows();
    let a = lin.state_matrix().unwrap().lu();
    let m_inv = lin.mass.clone().try_inverse().unwrap();
    let mut compliance = DMatrix::zeros(n, n);
    for j in 0..n {
        let mut rhs = nalgebra::DVector::zeros(4 * n);
        for i in 0..n {
            rhs[3 * n + i] = -m_inv[(i, j)];
        }
        let x = a.solve(&rhs).unwrap();
        for i in 0..n {
            compliance[(i, j)] = x[n + i];
        }
    }
    compliance.try_inverse().unwrap()
}

/// T, the modes of (K + G, M) (T' M T = I), computed here with nalgebra.
fn modes(lin: &CoupledLoop) -> DMatrix<f64> {
    let l = lin.mass.clone().cholesky().unwrap().l();
    let l_inv = l.clone().try_inverse().unwrap();
    let s = &l_inv * (&lin.stiffness + &lin.dg_dq) * l_inv.transpose();
    let s = (&s + s.transpose()) * 0.5;
    l_inv.transpose() * s.symmetric_eigen().eigenvectors
}

/// The design's claim T^-T diag([T' K_tot T]_ii) T^-1, T the modes of (K + G, M) computed
/// here with nalgebra.
fn claimed_stiffness(lin: &CoupledLoop, k_tot: &[f64]) -> DMatrix<f64> {
    let t = modes(lin);
    let kt = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(k_tot));
    let modal = t.transpose() * kt * &t;
    let t_inv = t.try_inverse().unwrap();
    t_inv.transpose() * DMatrix::from_diagonal(&modal.diagonal()) * t_inv
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / b.amax()
}

/// At random configurations, loads, presets of k_tot and mech ratios, on planar_2r and
/// arm7, online and at q_d: the static stiffness of the coupled loop is the design's
/// claim to 1e-6 (where every mode's tie is feasible), every eigenvalue is stable, and the
/// distance of the static stiffness from K_tot and the minimum damping are printed.
#[test]
fn modal_total_stiffness_static_stiffness_is_the_designed_one() {
    let mut rnd = lcg(17);
    for name in ["planar_2r", "arm7"] {
        for gravity in [GravityCompensation::Online, GravityCompensation::Desired] {
            let (mut cases, mut worst_xi, mut worst_off) = (0, f64::INFINITY, 0.0f64);
            let mut infeasible = 0;
            for _ in 0..60 {
                let (qa, load) = (rnd() < 0.5, 2.0 * rnd());
                let q: Vec<f64> = (0..7).map(|_| 3.0 * rnd() - 1.5).collect();
                let r = robot(name, qa, load);
                let n = r.n();
                let k_tot: Vec<f64> = (0..n).map(|_| 20.0 + 80.0 * rnd()).collect();
                let ratio = 2.0 + 2.0 * rnd();
                let Some((_, lin)) = modal_total_at(&r, gravity, &q, &k_tot, ratio) else {
                    continue;
                };
                cases += 1;
                let xi = lin.damping().unwrap();
                assert!(xi[0] > 0.0, "{name} {gravity:?} q {q:?}: damping {xi:?}");
                worst_xi = worst_xi.min(xi[0]);
                let stat = static_stiffness(&lin);
                let mut claim = claimed_stiffness(&lin, &k_tot);
                if gravity == GravityCompensation::Desired {
                    // at q_d gravity adds in parallel, mode by mode: T^-T diag(gamma) T^-1
                    claim += claimed_gravity(&lin);
                }
                let e = rel(&stat, &claim);
                if !tie_feasible(&lin, &k_tot, gravity) {
                    infeasible += 1;
                    continue;
                }
                assert!(
                    e < 1e-6,
                    "{name} {gravity:?}: static {stat} claim {claim} ({e:e})"
                );
                let kt = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&k_tot));
                if gravity == GravityCompensation::Online {
                    worst_off = worst_off.max(rel(&stat, &kt));
                }
            }
            eprintln!(
                "{name} {gravity:?}: {cases} cases ({infeasible} with a mode's tie infeasible), \
                 min damping {worst_xi:.3}, max |K_stat - K_tot| / max K_tot {worst_off:.3e}"
            );
            assert!(cases > 20, "{name}: {cases}");
        }
    }
}

/// The random arm7 case with gravity at q_d that had an unstable mode (the first of the five
/// of 60 in `modal_total_stiffness_static_stiffness_is_the_designed_one` before the fix):
/// the shoulder mode's gravity stiffness gamma is more destabilising than the stiffness
/// asked along it, so no tie (16) of that mode is stable (the tied family had no member and
/// the optimiser behind it ended at 1 + kt = 1e-3 with a real pole at +0.24 rad/s). The
/// mode keeps the free design: every eigenvalue at the target damping, the static stiffness
/// positive along every mode, the asked [T' K_tot T]_ii + gamma_i along the others.
#[test]
fn modal_total_stiffness_at_q_d_keeps_the_free_design_where_no_tie_is_stable() {
    let r = robot("arm7", false, 1.4587475240201904);
    let q = [
        0.0019357049386667935,
        -0.24075867875202883,
        -0.14765192798949567,
        0.03426015190680598,
        1.4225519965794042,
        0.1361322351038039,
        0.20840328108031247,
    ];
    let k_tot = [
        30.327212437628273,
        54.89286162121637,
        64.61340808291197,
        25.466053630379612,
        79.1750748321654,
        81.41708067063699,
        95.5344890521693,
    ];
    let at_q_d = GravityCompensation::Desired;
    let (_, lin) = modal_total_at(&r, at_q_d, &q, &k_tot, 3.11210224090029).unwrap();
    assert!(!tie_feasible(&lin, &k_tot, at_q_d));
    let xi = lin.damping().unwrap();
    for x in &xi {
        assert!((x - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6, "{xi:?}");
    }
    let t = modes(&lin);
    let kt = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&k_tot));
    let along = (t.transpose() * kt * &t).diagonal();
    let g = (t.transpose() * &lin.dg_dq * &t).diagonal();
    let stat = (t.transpose() * static_stiffness(&lin) * &t).diagonal();
    let mut free = 0;
    for i in 0..stat.len() {
        let asked = along[i] + g[i];
        assert!(stat[i] > 0.0, "mode {i}: static stiffness {}", stat[i]);
        if asked > 0.0 {
            assert!((stat[i] - asked).abs() <= 1e-6 * along.amax(), "mode {i}");
        } else {
            free += 1;
            eprintln!(
                "mode {i}: asked {} + gamma {} = {asked}, free design {}",
                along[i], g[i], stat[i]
            );
        }
    }
    assert_eq!(free, 1);
}

/// T^-T diag(lambda_i - d_i) T^-1 with d_i = [T' K T]_ii: gravity mode by mode.
fn claimed_gravity(lin: &CoupledLoop) -> DMatrix<f64> {
    let t = modes(lin);
    let g = t.transpose() * &lin.dg_dq * &t;
    let t_inv = t.try_inverse().unwrap();
    t_inv.transpose() * DMatrix::from_diagonal(&g.diagonal()) * t_inv
}

/// Whether every mode's tie (16) is feasible: 0 < kappa_i < d_i, and with gravity at q_d
/// kappa_i + gamma_i > 0 (a stable tie exists; else the scheduler keeps the free design or
/// kappa_i = 0, and the mode is stiffer than asked).
fn tie_feasible(lin: &CoupledLoop, k_tot: &[f64], gravity: GravityCompensation) -> bool {
    let t = modes(lin);
    let kt = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(k_tot));
    let along = (t.transpose() * kt * &t).diagonal();
    let d = (t.transpose() * &lin.stiffness * &t).diagonal();
    let g = (t.transpose() * &lin.dg_dq * &t).diagonal();
    (0..d.len()).all(|i| {
        let (kappa, stable) = match gravity {
            GravityCompensation::Online => (along[i] - g[i], true),
            GravityCompensation::Desired => (along[i], along[i] + g[i] > 0.0),
        };
        kappa > 0.0 && kappa < d[i] && stable
    })
}

/// arm7 with VS-Joints at q_d = (0.3 .. -0.2), k_tot = (80 .. 40) N m/rad, mech_ratio 3,
/// gravity online (the decentralised mode's case, `total_stiffness_tests`): the linearised
/// loop has every eigenvalue at damping 1/sqrt(2) (printed: the slowest mode, and the
/// static stiffness's distance from K_tot); in a simulation (full model) it comes to rest
/// at q_d within 1e-6 rad after a smooth move from q = 0 (at a 5 kHz control rate), and a
/// constant 1.5 N m elbow torque (1 kHz) deflects it by K_stat^-1 tau_ext (the design's
/// static stiffness) within 2 %.
#[test]
fn arm7_modal_total_stiffness_rests_at_q_d_and_deflects_as_designed() {
    use crate::sim::{ExternalTorque, Reference};
    let r = arm7();
    let n = r.n();
    let q_d = arm7_q_d(n);
    let k_tot = arm7_k_tot(n);
    let online = GravityCompensation::Online;
    let (c, lin) = modal_total_at(&r, online, &q_d, &k_tot, 3.0).unwrap();
    let xi = lin.damping().unwrap();
    assert!(
        (xi[0] - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6,
        "{xi:?}"
    );
    let ev = lin.eigenvalues().unwrap();
    let slowest = *ev
        .iter()
        .min_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap();
    let fastest = *ev
        .iter()
        .max_by(|a, b| a.norm().total_cmp(&b.norm()))
        .unwrap();
    eprintln!(
        "arm7 modal: fastest eigenvalue {fastest} ({:.0} rad/s)",
        fastest.norm()
    );
    let stat = static_stiffness(&lin);
    let kt = DMatrix::from_diagonal(&nalgebra::DVector::from_column_slice(&k_tot));
    eprintln!(
        "arm7 modal total stiffness: slowest eigenvalue {slowest} ({:.3} Hz), \
         max |K_stat - K_tot| / max K_tot {:.3e}, diag K_stat {:?}",
        slowest.norm() / (2.0 * std::f64::consts::PI),
        rel(&stat, &kt),
        stat.diagonal().as_slice()
    );
    let sigma_d = c.sigma_d().to_vec();
    let plant = full(&r);
    let mut data = RobotData::new(&plant);

    // rest at q_d after a move from q = 0
    let (mut c, _) = modal_total_at(&r, online, &q_d, &k_tot, 3.0).unwrap();
    let q0 = vec![0.0; n];
    let mut scen = RobotScenario::hold(&q0, &sigma_d);
    for (i, reference) in scen.references.iter_mut().enumerate() {
        *reference = Reference::SmoothStep {
            q0: 0.0,
            q1: q_d[i],
            t0: 0.1,
            duration: 0.6,
        };
    }
    // at a 5 kHz control rate: at 1 kHz the sampling leaves a residual oscillation of
    // ~5e-5 rad (docs/control.md Sec. 8: the fastest modes, printed above, are a few
    // hundred rad/s)
    // 5 s: the slowest mode (printed above, ~4.7 1/s) has decayed by exp(-20) after the move
    let fast = SimConfig {
        control_dt: 2e-4,
        ..super::config(5.0)
    };
    c.reset();
    let res = simulate_robot(&plant, &mut data, &mut c, &scen, &fast).unwrap();
    assert!(res.completed(), "{:?}", res.error);
    let last =
        |res: &RobotResult, i: usize| *res.signal(&format!("q_{}", i + 1)).unwrap().last().unwrap();
    let rest: Vec<f64> = (0..n).map(|i| last(&res, i) - q_d[i]).collect();
    eprintln!("rest error {rest:?}");
    for (i, &e) in rest.iter().enumerate() {
        assert!(
            e.abs() < 1e-6,
            "joint {i}: rests {e} rad off q_d = {}",
            q_d[i]
        );
    }

    // a constant elbow torque from that rest: Delta q = K_stat^-1 tau_ext
    let tau_ext = 1.5;
    let mut scen2 = RobotScenario::hold(&q_d, &sigma_d);
    scen2.initial = (0..6 * n)
        .map(|k| {
            let name = ["theta", "q", "sigma", "dtheta", "dq", "dsigma"][k / n];
            res.signal(&format!("{name}_{}", k % n + 1))
                .and_then(|v| v.last().copied())
                .unwrap_or(0.0)
        })
        .collect();
    scen2.disturbances[3] = ExternalTorque::Constant {
        tau: tau_ext,
        t0: 0.1,
    };
    let res2 = simulate_robot(&plant, &mut data, &mut c, &scen2, &super::config(5.0)).unwrap();
    assert!(res2.completed(), "{:?}", res2.error);
    let mut e = nalgebra::DVector::zeros(n);
    e[3] = tau_ext;
    let designed = stat.clone().try_inverse().unwrap() * &e;
    let asked = kt.try_inverse().unwrap() * &e;
    let dq: Vec<f64> = (0..n).map(|i| last(&res2, i) - q_d[i]).collect();
    eprintln!(
        "deflection {dq:?}\n designed {:?}\n K_tot^-1 tau {:?}",
        designed.as_slice(),
        asked.as_slice()
    );
    for i in 0..n {
        assert!(
            (dq[i] - designed[i]).abs() <= 0.02 * designed[3].abs(),
            "joint {i}: {} vs designed {}",
            dq[i],
            designed[i]
        );
    }
}

/// planar_2r (VS-Joints, full model) in the modal total-stiffness mode with online gravity
/// rests at q_d within 1e-6 rad after a smooth move from q = 0, its adjusters at sigma_d.
#[test]
fn planar_2r_modal_total_stiffness_rests_at_q_d() {
    use crate::sim::Reference;
    let r = robot("planar_2r", false, 1.0);
    let (q_d, k_tot) = ([0.3, -0.2], [80.0, 40.0]);
    let online = GravityCompensation::Online;
    let (mut c, _) = modal_total_at(&r, online, &q_d, &k_tot, 3.0).unwrap();
    let sigma0 = c.sigma_d().to_vec();
    let plant = full(&r);
    let mut scen = RobotScenario::hold(&[0.0, 0.0], &sigma0);
    for (i, reference) in scen.references.iter_mut().enumerate() {
        *reference = Reference::SmoothStep {
            q0: 0.0,
            q1: q_d[i],
            t0: 0.1,
            duration: 0.6,
        };
    }
    c.reset();
    let mut data = RobotData::new(&plant);
    let res = simulate_robot(&plant, &mut data, &mut c, &scen, &super::config(6.0)).unwrap();
    assert!(res.completed(), "{:?}", res.error);
    for (i, &qd) in q_d.iter().enumerate() {
        let q = *res.signal(&format!("q_{}", i + 1)).unwrap().last().unwrap();
        assert!((q - qd).abs() < 1e-6, "joint {i}: rests at {q}, q_d = {qd}");
    }
}
