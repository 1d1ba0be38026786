//! The paper's controller (12) on every joint of a robot, decentralised as DLR ran it:
//! joint i is scheduled every control step on its own k_phi,i, J_q,i = M_ii(q) and
//! dg_i/dq_i = [dg/dq]_ii(q_d), with the single joint's damping targets (14), gain bounds
//! and scheduler.
//!
//! Nominal values generalise (11), (13): tau_d = M(q_d) ddq_d + C(q_d, dq_d) dq_d + g(q_d)
//! (RNEA; g(q) measured with online gravity compensation), phi_d,i = phi_i(tau_d,i,
//! sigma_i), theta_d,i = q_d,i + phi_d,i and tau_ff,i = J_theta,i ddtheta_d,i + tau_d,i.
//! The time derivatives of tau_d that theta_d's derivatives need are those of tau_d along
//! the curve s -> (q_d, dq_d, ddq_d)(t + s) expanded to the reference's 4th derivative:
//! that curve agrees with the trajectory to second order in s in every argument of RNEA,
//! so central differences in s give the exact first and second time derivatives up to
//! O(eps^2) (eps = 1e-4 s: relative error ~1e-8, far below the model errors).

use super::controller::{check_sigma, RigidTerms, RobotCommand, RobotController, RobotMeasurement};
use super::linear::CoupledLoop;
use super::modal::ModalWorkspace;
use super::modal_online::{gravity_error, modal_component, online_gravity_matrices};
use super::modal_total_stiffness::mode_total_stiffness;
use crate::control::nominal::motor_reference;
use crate::control::robust::{
    floor_frequency, robust_bounds, stiffest_k_phi, RobustDesign, ROBUST_RATIOS,
};
use crate::control::state_feedback::{
    check_inputs, check_total_stiffness, feedback_law, torque_estimate, total_stiffness_preset,
};
use crate::control::{
    Design, FeedForward, GainBounds, GainScheduler, GravityCompensation, LinearPlant, Nominal,
    PoleTargets, ScheduleOn,
};
use crate::controller::{Gains, Measurement, ReferenceSample};
use crate::error::{finite, Result, VsaError};
use crate::preset::DeflectionBracket;
use crate::rigid::{
    crba, crba_diagonal, gravity_jacobian, gravity_jacobian_diagonal, gravity_torque, rnea,
    rnea_near_pair, world_kinematics_near, RigidBodyData,
};
use crate::robot::Robot;
use nalgebra::{DMatrix, DVector};

/// Virtual time step of the central differences of tau_d along the reference (s).
const EPS: f64 = 1e-4;

/// How the gains of the joints are designed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum GainStructure {
    /// Joint by joint on k_phi,i, M_ii(q), [dg/dq]_ii (diagonal gain matrices).
    #[default]
    Decentralised,
    /// Mode by mode of (K_phi + dg/dq, M(q)), transformed back to coupled gain matrices
    /// (see [`super::modal`] and docs/control.md). Needs the full feed-forward.
    Modal,
}

/// The scheduler of the modal design: the single joint's damping targets (14), without
/// gain bounds. The single joint's sign bounds would mean the same per mode, but measured
/// on random configurations, presets and loads they bind in about 1 % of the cases and
/// then cost damping (down to 0.61 on `planar_2r`) or, on `arm7` under a heavy load, left
/// an unstable mode (docs/control.md, Sec. 8). Bounds of a scheduler passed to
/// [`RobotStateFeedback::new`] apply per mode in joint-equivalent units.
pub fn modal_scheduler() -> Result<GainScheduler> {
    scheduler_for(GainStructure::Modal, Design::Paper)
}

/// The scheduler of the decentralised design: the single joint's defaults.
pub fn joint_scheduler() -> Result<GainScheduler> {
    scheduler_for(GainStructure::Decentralised, Design::Paper)
}

/// The scheduler of `structure` under `design`: the single joint's scheduler of that
/// design (robust: [`ROBUST_RATIOS`], ks free in sign) per joint, or per mode (the paper's
/// modal design without bounds, see [`modal_scheduler`]). The robust design's bandwidth
/// floor is applied by [`RobotStateFeedback`] each step (it depends on M(q)).
pub fn scheduler_for(structure: GainStructure, design: Design) -> Result<GainScheduler> {
    let d = PoleTargets::default();
    let targets = match design {
        Design::Paper => d,
        Design::Robust => PoleTargets::new(d.xi(), ROBUST_RATIOS)?,
    };
    let bounds = match (structure, design) {
        // The robust bounds (kp, kd >= 0, kt >= -1, ks free) are invariant under the
        // mass normalisation of a mode, so they mean per mode what they mean per joint.
        (_, Design::Robust) => robust_bounds()?,
        // Measured, not assumed: the sign bounds bind in ~1 % of the random cases of
        // robot/tests/modal_bounds.rs and there cost damping or stability (docs/control.md).
        (GainStructure::Modal, Design::Paper) => {
            let g = |v: f64| Gains {
                kp: v,
                kd: v,
                kt: v,
                ks: v,
            };
            GainBounds::new(g(-1e15), g(1e15))?
        }
        (GainStructure::Decentralised, Design::Paper) => GainBounds::default(),
    };
    GainScheduler::new(bounds, targets, 40)
}

/// Settings of [`RobotStateFeedback`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotFeedbackConfig {
    /// Decentralised or modal design.
    pub structure: GainStructure,
    /// Feed-forward mode (as the single joint's).
    pub feed_forward: FeedForward,
    /// Gravity at q_d (Desired) or at the measured q (Online).
    pub gravity: GravityCompensation,
    /// Schedule on the measured or the nominal stiffness.
    pub schedule_on: ScheduleOn,
    /// Intrinsic spring damping assumed in the linearisation (N m s/rad, >= 0).
    pub damping: f64,
    /// The paper's design or the robust one's bandwidth floor (docs/control.md, Sec. 9:
    /// joint i's floor sqrt(k_stiff,i / M_ii(q)), mode i's sqrt([T' K_stiff T]_ii)). Pair
    /// it with the scheduler of the same design ([`scheduler_for`]).
    pub design: Design,
}

impl Default for RobotFeedbackConfig {
    /// Full feed-forward, gravity at q_d, measured stiffness, no damping: the single
    /// joint's `ControllerConfig::fixed_preset`.
    fn default() -> Self {
        Self {
            structure: GainStructure::Decentralised,
            feed_forward: FeedForward::Full,
            gravity: GravityCompensation::Desired,
            schedule_on: ScheduleOn::Measured,
            damping: 0.0,
            design: Design::Paper,
        }
    }
}

/// The gains of each joint: designed every step, or fixed (the fixed-gain baseline).
#[derive(Clone, Debug, PartialEq)]
pub enum RobotGainPolicy {
    /// Scheduled every control step.
    Scheduled,
    /// Constant gains per joint.
    Fixed(Vec<Gains>),
}

/// Decentralised scheduled state feedback (12) for a robot. No allocation in `step`.
#[derive(Clone, Debug)]
pub struct RobotStateFeedback {
    robot: Robot,
    rigid: RigidBodyData,
    schedulers: Vec<GainScheduler>,
    policy: RobotGainPolicy,
    config: RobotFeedbackConfig,
    sigma: Vec<f64>,
    /// Total-stiffness presets (15)-(17) per joint, `(k_tot, mech_ratio)`; `None`: the
    /// fixed presets `sigma`.
    total: Option<(Vec<f64>, f64)>,
    /// The adjuster set-points of this step.
    sigma_d: Vec<f64>,
    /// Per joint, the inverse's bracket at the last sigma_d (kept while the preset is).
    brackets: Vec<Option<DeflectionBracket>>,
    // workspaces
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    tau: [Vec<f64>; 3],
    /// (q, dq, ddq) of the curve points -EPS and +EPS.
    curve: [[Vec<f64>; 3]; 2],
    g_d: Vec<f64>,
    g_now: Vec<f64>,
    mass: Vec<f64>,
    dg_dq: Vec<f64>,
    /// Decentralised design: the diagonals of M(q) and dg/dq(q_d) (all it computes; the
    /// matrices above then hold only their diagonals) and the q, q_d they were taken at
    /// (for `coupled_loop`).
    diag: [Vec<f64>; 2],
    q_meas: Vec<f64>,
    q_ref: Vec<f64>,
    gains: Vec<Gains>,
    bounds_active: Vec<bool>,
    modal: ModalWorkspace,
    /// Per-joint nominal values and measurements of this step (the modal law needs all).
    nominal: Vec<Nominal>,
    tau_hat: Vec<f64>,
    taudot_hat: Vec<f64>,
    k_sched: Vec<f64>,
    b: Vec<f64>,
    err: [Vec<f64>; 4],
    stiff: Vec<f64>,
    /// k_phi at zero deflection at the stiffest preset, per joint (the robust floor).
    k_stiff: Vec<f64>,
    /// Modal coordinates of the last step: d_i, b_i, S (n x n), P = S^-1 (n x n).
    modal_d: Vec<f64>,
    modal_b: Vec<f64>,
    modal_s: Vec<f64>,
    modal_p: Vec<f64>,
    /// Joint-equivalent inertia of each mode, m_i = 1 / [T' T]_ii (kg m^2).
    modal_m: Vec<f64>,
    /// Online gravity: y = G (e_theta - K^-1 e_tau) of the last step (`modal_online`).
    modal_y: Vec<f64>,
    /// Whether the last step took its rigid-body terms from outside
    /// ([`RobotController::step_with_terms`]): then `mass` and `dg_dq` hold the full
    /// matrices given, `tau[1]` tau_d and `tau_rates` its first and second derivatives.
    external: bool,
    tau_rates: [Vec<f64>; 2],
}

impl RobotStateFeedback {
    /// `scheduler`: the single joint's scheduler (bounds, targets), cloned per joint;
    /// `sigma`: one preset per joint. Fixed gains must be finite, one per joint.
    pub fn new(
        robot: &Robot,
        scheduler: GainScheduler,
        policy: RobotGainPolicy,
        config: RobotFeedbackConfig,
        sigma: &[f64],
    ) -> Result<Self> {
        let n = robot.n();
        check_sigma(robot, sigma)?;
        finite("damping", config.damping)?;
        if config.damping < 0.0 {
            return Err(VsaError::Invalid {
                name: "damping",
                value: config.damping,
                valid: "must be >= 0",
            });
        }
        if let RobotGainPolicy::Fixed(g) = &policy {
            if g.len() != n {
                return Err(VsaError::Invalid {
                    name: "gains",
                    value: g.len() as f64,
                    valid: "one set of fixed gains per joint",
                });
            }
            for gi in g {
                for (name, v) in [("kp", gi.kp), ("kd", gi.kd), ("kt", gi.kt), ("ks", gi.ks)] {
                    finite(name, v)?;
                }
            }
        }
        if config.structure == GainStructure::Modal && config.feed_forward != FeedForward::Full {
            return Err(VsaError::Invalid {
                name: "feed_forward",
                value: 0.0,
                valid: "the modal design needs the full feed-forward",
            });
        }
        if config.structure == GainStructure::Modal && matches!(policy, RobotGainPolicy::Fixed(_)) {
            return Err(VsaError::Invalid {
                name: "gains",
                value: 0.0,
                valid: "fixed gains are per joint: use the decentralised structure",
            });
        }
        let z = |m: usize| vec![0.0; m];
        Ok(Self {
            rigid: RigidBodyData::new(robot.rigid()),
            robot: robot.clone(),
            schedulers: vec![scheduler; n],
            policy,
            config,
            sigma: sigma.to_vec(),
            total: None,
            sigma_d: sigma.to_vec(),
            brackets: vec![None; n],
            q: z(n),
            v: z(n),
            a: z(n),
            tau: [z(n), z(n), z(n)],
            curve: [[z(n), z(n), z(n)], [z(n), z(n), z(n)]],
            g_d: z(n),
            g_now: z(n),
            mass: z(n * n),
            dg_dq: z(n * n),
            diag: [z(n), z(n)],
            q_meas: z(n),
            q_ref: z(n),
            gains: vec![Gains::default(); n],
            bounds_active: vec![false; n],
            modal: ModalWorkspace::new(n),
            nominal: vec![Nominal::default(); n],
            tau_hat: z(n),
            taudot_hat: z(n),
            k_sched: z(n),
            b: robot
                .transmissions()
                .iter()
                .map(|p| p.joint().inertias().j_theta)
                .collect(),
            err: [z(n), z(n), z(n), z(n)],
            stiff: z(n * n),
            k_stiff: robot
                .transmissions()
                .iter()
                .map(|p| stiffest_k_phi(p.joint().element()))
                .collect(),
            modal_d: z(n),
            modal_b: z(n),
            modal_s: z(n * n),
            modal_p: z(n * n),
            modal_m: z(n),
            modal_y: z(n),
            external: false,
            tau_rates: [z(n), z(n)],
        })
    }

    /// Total-stiffness mode, (15)-(17) per joint: joint i realises the total stiffness
    /// `k_tot[i]` (N m/rad, > 0) with the mechanical stiffness `mech_ratio * k_tot[i]`
    /// (`mech_ratio` > 1) clamped to the range feasible at its tau_d, sigma_d,i from the
    /// element's inverse every step, and kp tied to kt by (16). Scheduled gains only. The
    /// modal design ties each mode to the stiffness [T' K_tot T]_ii along its shape
    /// (`modal_total_stiffness`, docs/control.md Sec. 8). With a small k_tot the
    /// link is held by the springs, not the controller: use online gravity compensation
    /// (then joint i is designed for k_tot,i - [dg/dq]_ii and its gains mapped to the
    /// online loop, `online_gravity_gains`, docs/control.md Sec. 8).
    pub fn with_total_stiffness(mut self, k_tot: &[f64], mech_ratio: f64) -> Result<Self> {
        if k_tot.len() != self.robot.n() {
            return Err(VsaError::Invalid {
                name: "k_tot",
                value: k_tot.len() as f64,
                valid: "one total stiffness per joint",
            });
        }
        for &k in k_tot {
            check_total_stiffness(k, mech_ratio)?;
        }
        if self.policy != RobotGainPolicy::Scheduled {
            return Err(VsaError::Invalid {
                name: "k_tot",
                value: k_tot[0],
                valid: "a total stiffness needs scheduled gains",
            });
        }
        self.total = Some((k_tot.to_vec(), mech_ratio));
        Ok(self)
    }

    /// The adjuster set-points of the last step, per joint.
    pub fn sigma_d(&self) -> &[f64] {
        &self.sigma_d
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }
    /// The adjuster presets, per joint.
    pub fn sigma(&self) -> &[f64] {
        &self.sigma
    }
    /// The gains of the last step, per joint (per mode, in ascending modal frequency, for
    /// the modal design).
    pub fn gains(&self) -> &[Gains] {
        &self.gains
    }
    /// Whether a gain bound was active in the last step, per joint.
    pub fn bounds_active(&self) -> &[bool] {
        &self.bounds_active
    }

    /// The linearised robot and the gain matrices of the last step, in the convention
    /// `tau_m = tau_ff + Kp e_theta + Kd de_theta + Kt e_tau + Ks de_tau` (the matrix form
    /// of (12)): diagonal for the decentralised design, T^-T diag(kp) T^-1 (and T' for the
    /// torque gains) for the modal one. For analysis (allocates).
    pub fn coupled_loop(&self) -> CoupledLoop {
        let n = self.robot.n();
        let mat = |v: &[f64]| DMatrix::from_row_slice(n, n, v);
        let diag = |v: &[f64]| DMatrix::from_diagonal(&DVector::from_column_slice(v));
        let pick = |f: fn(&Gains) -> f64| self.gains.iter().map(f).collect::<Vec<_>>();
        let (kp, kd, kt, ks) = (
            pick(|g| g.kp),
            pick(|g| g.kd),
            pick(|g| g.kt),
            pick(|g| g.ks),
        );
        let gains = match self.config.structure {
            GainStructure::Decentralised => [diag(&kp), diag(&kd), diag(&kt), diag(&ks)],
            GainStructure::Modal => {
                // gains are stored by sorted slot; mode i = order[slot]
                // the gains are reported in joint-equivalent units: kp, kd over m_i
                let by_mode = |v: &[f64], plus: f64, per_inertia: bool| {
                    let mut m = vec![0.0; n];
                    for (slot, &i) in self.modal.order.iter().enumerate() {
                        let scale = if per_inertia { self.modal_m[i] } else { 1.0 };
                        m[i] = v[slot] / scale + plus;
                    }
                    diag(&m)
                };
                let s_mat = mat(&self.modal_s);
                let p_mat = mat(&self.modal_p);
                let r_mat = mat(&self.modal.t_inv_t).transpose();
                let d = diag(&self.modal_d);
                let b_inv = diag(&self.modal_b.iter().map(|b| 1.0 / b).collect::<Vec<_>>());
                let k_inv = diag(&self.k_sched.iter().map(|k| 1.0 / k).collect::<Vec<_>>());
                let bsb = diag(&self.b) * &s_mat * b_inv;
                let pr = &p_mat - &r_mat;
                let kt1 = by_mode(&kt, 1.0, false);
                let ks_m = by_mode(&ks, 0.0, false);
                [
                    &bsb * (by_mode(&kp, 0.0, true) * &p_mat + &kt1 * &d * &pr),
                    &bsb * (by_mode(&kd, 0.0, true) * &p_mat + &ks_m * &d * &pr),
                    &bsb * &kt1 * &d * &r_mat * &k_inv - DMatrix::identity(n, n),
                    &bsb * &ks_m * &d * &r_mat * &k_inv,
                ]
            }
        };
        let [mut kp, kd, mut kt, ks] = gains;
        let (mass, dg_dq) = self.coupled_inputs();
        let online = self.config.gravity == GravityCompensation::Online;
        if online && self.config.structure == GainStructure::Modal {
            // the gains the modal step runs under online gravity (`modal_online`)
            (kp, kt) = online_gravity_matrices(&kp, &kt, &diag(&self.k_sched), &mat(&dg_dq));
        }
        CoupledLoop {
            online_gravity: online,
            mass: mat(&mass),
            motor: diag(&self.b),
            stiffness: diag(&self.k_sched),
            dg_dq: mat(&dg_dq),
            kp,
            kd,
            kt,
            ks,
        }
    }

    /// Decentralised (12): joint i's scheduler on (J_theta,i, M_ii(q), k_phi,i, G_ii).
    fn decentralised_law(
        &mut self,
        meas: &RobotMeasurement<'_>,
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        let n = self.robot.n();
        for i in 0..n {
            let joint = self.robot.transmissions()[i].joint();
            let (gains, active) = match &self.policy {
                RobotGainPolicy::Fixed(g) => (g[i], false),
                RobotGainPolicy::Scheduled => {
                    let lin = LinearPlant::with_damping(
                        joint.inertias().j_theta,
                        self.mass[i * n + i],
                        self.k_sched[i],
                        self.dg_dq[i * n + i],
                        self.config.damping,
                    )?;
                    let w_floor = floor_frequency(self.k_stiff[i], self.mass[i * n + i]);
                    let online = self.config.gravity == GravityCompensation::Online;
                    let gamma = self.dg_dq[i * n + i];
                    // Online: design the equivalent loop with g at q_d, whose static
                    // stiffness k_tot,i - gamma plus gravity is k_tot,i (docs/control.md).
                    let total = self.total.as_ref().map(|(k, _)| match online {
                        true => (k[i] - gamma).max(0.0),
                        false => k[i],
                    });
                    let s = &mut self.schedulers[i];
                    let (g, active) = schedule_joint(s, self.config.design, w_floor, &lin, total)?;
                    if online {
                        let g = online_gravity_gains(&g, self.k_sched[i], gamma);
                        let clipped = s.bounds().clip(&g);
                        let active = active || clipped != g;
                        (clipped, active)
                    } else {
                        (g, active)
                    }
                }
            };
            let (theta_cmd, tau) = feedback_law(
                self.config.feed_forward,
                &gains,
                &self.nominal[i],
                &joint_measurement(meas, i),
                self.tau_hat[i],
                self.taudot_hat[i],
            )?;
            cmd.tau_theta[i] = tau;
            cmd.theta_d[i] = theta_cmd;
            self.gains[i] = gains;
            self.bounds_active[i] = active;
        }
        Ok(())
    }

    /// Modal (12), exact for the linearised coupled loop (derivation in docs/control.md):
    /// with q = T eta (T' M T = I, T' (K + G) T = Lambda) and motor coordinates
    /// theta = S zeta, S = K^-1 T^-T D, D = diag(d_i), d_i = [T' K T]_ii, the link equations
    /// decouple into eta_i'' + lambda_i eta_i = d_i zeta_i; the fully actuated motor side
    /// is decoupled by the law itself, tau_m = tau_ff - e_tau + B S (w / b), so that every
    /// mode is the single joint (J_theta = b_i = [S' B S]_ii, J_q = 1, k_phi = d_i,
    /// dg/dq = lambda_i - d_i) under its own single-joint gains.
    fn modal_law(&mut self, meas: &RobotMeasurement<'_>, cmd: &mut RobotCommand) -> Result<()> {
        let n = self.robot.n();
        self.stiff.copy_from_slice(&self.dg_dq);
        for i in 0..n {
            self.stiff[i * n + i] += self.k_sched[i];
            let nom = &self.nominal[i];
            self.err[0][i] = nom.theta_d - meas.theta[i];
            self.err[1][i] = nom.dtheta_d - meas.dtheta[i];
            self.err[2][i] = nom.tau_d - self.tau_hat[i];
            self.err[3][i] = nom.dtau_d - self.taudot_hat[i];
            cmd.tau_theta[i] = nom.tau_ff - self.err[2][i];
            cmd.theta_d[i] = nom.theta_d;
        }
        self.modal.decompose(&self.mass, &self.stiff)?;
        self.modal_coordinates();
        let online = self.config.gravity == GravityCompensation::Online;
        if online {
            let (e, k) = (&self.err, &self.k_sched);
            gravity_error(&self.dg_dq, &e[0], &e[2], k, &mut self.modal_y);
        }
        for slot in 0..n {
            let i = self.modal.order[slot];
            let (d, b, m) = (self.modal_d[i], self.modal_b[i], self.modal_m[i]);
            // The mode as the single joint in joint-equivalent units (scaled by m_i, so
            // that the bounds mean what they mean per joint; the closed loop is the same).
            let lin = LinearPlant::new(b * m, m, d * m, (self.modal.lambda[i] - d) * m)?;
            // the mode's link frequency at the stiffest presets
            let k_floor = self.modal.modal_diagonal(&self.k_stiff, i) * m;
            let w_floor = floor_frequency(k_floor, m);
            let total = self
                .total
                .as_ref()
                .map(|(k, _)| mode_total_stiffness(&self.modal, k, i, d, online) * m);
            let s = &mut self.schedulers[slot];
            let (mode_gains, active) = schedule_joint(s, self.config.design, w_floor, &lin, total)?;
            let g = modal_units(&mode_gains, m);
            // P e, R e and R K^-1 e_tau of mode i
            let (mut pe, mut ped, mut re, mut red, mut rt, mut rtd) =
                (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
            for j in 0..n {
                let (p, r) = (self.modal_p[i * n + j], self.modal.t_inv_t[j * n + i]);
                pe += p * self.err[0][j];
                ped += p * self.err[1][j];
                re += r * self.err[0][j];
                red += r * self.err[1][j];
                rt += r * self.err[2][j] / self.k_sched[j];
                rtd += r * self.err[3][j] / self.k_sched[j];
            }
            let mut w = g.kp * pe
                + g.kd * ped
                + (g.kt + 1.0) * d * (pe - re + rt)
                + g.ks * d * (ped - red + rtd);
            if online {
                // the online loop made the designed one (`modal_online`)
                let a = g.kp + (g.kt + 1.0) * d;
                w += a / d * modal_component(&self.modal.t, &self.modal_y, i);
            }
            for j in 0..n {
                cmd.tau_theta[j] += self.b[j] * self.modal_s[j * n + i] * w / b;
            }
            self.gains[slot] = mode_gains;
            self.bounds_active[slot] = active;
        }
        Ok(())
    }

    /// d_i = [T' K T]_ii, S = K^-1 T^-T D, P = S^-1 = D^-1 T' K, b_i = [S' B S]_ii.
    fn modal_coordinates(&mut self) {
        let n = self.robot.n();
        let (t, tit) = (&self.modal.t, &self.modal.t_inv_t);
        for i in 0..n {
            let d = self.modal.modal_diagonal(&self.k_sched, i);
            self.modal_d[i] = d;
            let mut b = 0.0;
            for j in 0..n {
                let s = tit[j * n + i] * d / self.k_sched[j];
                self.modal_s[j * n + i] = s;
                self.modal_p[i * n + j] = t[j * n + i] * self.k_sched[j] / d;
                b += self.b[j] * s * s;
            }
            self.modal_b[i] = b;
            self.modal_m[i] = 1.0 / self.modal.modal_diagonal_ones(i);
        }
    }

    /// The full M(q) and dg/dq(q_d) of the last step (row-major): the step's own for the
    /// modal design and for terms given from outside; recomputed at the step's q and q_d for the decentralised one, whose
    /// step computes only their diagonals (the same calls as before, so equal bit for bit
    /// to what the step used to hold).
    fn coupled_inputs(&self) -> (Vec<f64>, Vec<f64>) {
        if self.config.structure == GainStructure::Modal || self.external {
            return (self.mass.clone(), self.dg_dq.clone());
        }
        let n = self.robot.n();
        let model = self.robot.rigid();
        let mut data = RigidBodyData::new(model);
        let (mut mass, mut dg_dq) = (vec![0.0; n * n], vec![0.0; n * n]);
        // Cannot fail: every length is the model's nv.
        if crba(model, &mut data, &self.q_meas, &mut mass).is_err()
            || gravity_jacobian(model, &mut data, &self.q_ref, &mut dg_dq).is_err()
        {
            return (self.mass.clone(), self.dg_dq.clone());
        }
        (mass, dg_dq)
    }

    /// The rigid-body inputs of a step: dg/dq and g at q_d, tau_d at s = 0, -EPS, +EPS
    /// (full feed-forward), M at the measured q and g there (online compensation).
    /// The decentralised design computes only the diagonals of M and dg/dq. The world
    /// kinematics of q_d are computed once (dg/dq, g and the RNEA at s = 0, whose curve
    /// point is q_d bit for bit); those of q_d, of the curve points q_d +- EPS (both in one
    /// pass, `rnea_near_pair`) and of the measured q take the joint sines and cosines by
    /// angle addition from the last exact ones, joint by joint within 1e-2 rad
    /// (`world_kinematics_near`, exact to rounding), which saves their `sin_cos`.
    fn rigid_inputs(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
    ) -> Result<()> {
        let n = self.robot.n();
        let decentralised = self.config.structure == GainStructure::Decentralised;
        let model = self.robot.rigid();
        // q_d moves little from step to step: its pose near the last one's
        world_kinematics_near(model, &mut self.rigid, &self.q)?;
        // Gravity stiffness at q_d (as the single joint's (9)) and g(q_d).
        if decentralised {
            let diag_g = &mut self.diag[1];
            gravity_jacobian_diagonal(model, &mut self.rigid, &self.q, diag_g)?;
            for (i, &g) in diag_g.iter().enumerate() {
                self.dg_dq[i * n + i] = g;
            }
            self.q_ref.copy_from_slice(&self.q);
        } else {
            gravity_jacobian(model, &mut self.rigid, &self.q, &mut self.dg_dq)?;
        }
        gravity_torque(model, &mut self.rigid, &self.q, &mut self.g_d)?;
        if self.config.feed_forward == FeedForward::Full {
            self.desired_torque_at(reference, 0.0, 1)?;
            self.desired_torque_near_pair(reference)?;
        }
        // Link inertia at the measured configuration: J_q,i = M_ii(q).
        let model = self.robot.rigid();
        world_kinematics_near(model, &mut self.rigid, meas.q)?;
        if decentralised {
            let diag_m = &mut self.diag[0];
            crba_diagonal(model, &mut self.rigid, meas.q, diag_m)?;
            for (i, &m) in diag_m.iter().enumerate() {
                self.mass[i * n + i] = m;
            }
            self.q_meas.copy_from_slice(meas.q);
        } else {
            crba(model, &mut self.rigid, meas.q, &mut self.mass)?;
        }
        if self.config.gravity == GravityCompensation::Online {
            gravity_torque(model, &mut self.rigid, meas.q, &mut self.g_now)?;
        } else {
            self.g_now.copy_from_slice(&self.g_d);
        }
        Ok(())
    }

    /// The rigid-body inputs of a step given from outside (checked by the caller): M(q),
    /// dg/dq and g at q_d, tau_d and its two time derivatives; g at q_d also stands for
    /// g(q) (gravity compensation at q_d).
    fn external_inputs(&mut self, terms: &RigidTerms<'_>) {
        self.mass.copy_from_slice(terms.mass);
        self.dg_dq.copy_from_slice(terms.gravity_jacobian);
        self.g_d.copy_from_slice(terms.gravity);
        self.g_now.copy_from_slice(terms.gravity);
        self.tau[1].copy_from_slice(terms.tau_d);
        self.tau_rates[0].copy_from_slice(terms.dtau_d);
        self.tau_rates[1].copy_from_slice(terms.ddtau_d);
    }

    /// tau_d at s = -EPS and +EPS along the reference's Taylor curve, into `self.tau[0]`
    /// and `self.tau[2]`: both points in one pass near q_d's kinematics
    /// ([`rnea_near_pair`], equal to two [`Self::desired_torque_at`] to rounding).
    fn desired_torque_near_pair(&mut self, reference: &[ReferenceSample]) -> Result<()> {
        for (k, s) in [-EPS, EPS].into_iter().enumerate() {
            let [q, v, a] = &mut self.curve[k];
            for (i, r) in reference.iter().enumerate() {
                let (q, v, a) = (&mut q[i], &mut v[i], &mut a[i]);
                (*q, *v, *a) = curve_point(r, s);
            }
        }
        let [lo, hi] = &self.curve;
        let [tau_lo, _, tau_hi] = &mut self.tau;
        rnea_near_pair(
            self.robot.rigid(),
            &mut self.rigid,
            [&lo[0], &hi[0]],
            [&lo[1], &hi[1]],
            [&lo[2], &hi[2]],
            [tau_lo, tau_hi],
        )
    }

    /// tau_d at virtual time `s` along the reference's Taylor curve, into `self.tau[slot]`.
    fn desired_torque_at(
        &mut self,
        reference: &[ReferenceSample],
        s: f64,
        slot: usize,
    ) -> Result<()> {
        for (i, r) in reference.iter().enumerate() {
            (self.q[i], self.v[i], self.a[i]) = curve_point(r, s);
        }
        // s = 0: q_d's kinematics, computed in full just before; s = +-EPS: near them.
        world_kinematics_near(self.robot.rigid(), &mut self.rigid, &self.q)?;
        rnea(
            self.robot.rigid(),
            &mut self.rigid,
            &self.q,
            &self.v,
            &self.a,
            &mut self.tau[slot],
        )
    }
}

/// The reference's Taylor curve at virtual time `s` (s): (q, dq, ddq) to its 4th
/// derivative.
#[inline]
fn curve_point(r: &ReferenceSample, s: f64) -> (f64, f64, f64) {
    let (s2, s3, s4) = (s * s / 2.0, s * s * s / 6.0, s * s * s * s / 24.0);
    (
        r.q + s * r.dq + s2 * r.ddq + s3 * r.d3q + s4 * r.d4q,
        r.dq + s * r.ddq + s2 * r.d3q + s3 * r.d4q,
        r.ddq + s * r.d3q + s2 * r.d4q,
    )
}

/// One scheduling step of `scheduler` on `lin` (with the total stiffness `k_tot` when
/// given): the robust design floors the targets at `w_floor` for this step, as the single
/// joint's controller does ([`RobustDesign::schedule`]); the paper's leaves them untouched.
#[inline]
fn schedule_floored(
    scheduler: &mut GainScheduler,
    design: Design,
    w_floor: f64,
    lin: &LinearPlant,
    k_tot: Option<f64>,
) -> Result<crate::control::ScheduleOutput> {
    let robust = match design {
        Design::Robust => RobustDesign {
            w_floor,
            integral_ratio: 0.0,
        },
        Design::Paper => RobustDesign::default(),
    };
    Ok(robust.schedule(scheduler, lin, k_tot)?.0)
}

/// [`schedule_floored`] for the decentralised and the modal law, which use only the gains
/// and whether a bound is active: the paper's design without a total stiffness (targets
/// not floored) takes the scheduler's lean path, [`GainScheduler::schedule_gains`] (the
/// same values; with a control period, the sampling-aware gains without their poles).
// always: both steps' hot path (outlined, it costs ~26 instructions per call)
#[inline(always)]
fn schedule_joint(
    scheduler: &mut GainScheduler,
    design: Design,
    w_floor: f64,
    lin: &LinearPlant,
    k_tot: Option<f64>,
) -> Result<(Gains, bool)> {
    if design == Design::Paper && k_tot.is_none() {
        return scheduler.schedule_gains(lin);
    }
    let out = schedule_floored(scheduler, design, w_floor, lin, k_tot)?;
    Ok((out.gains, out.bounds_active))
}

/// The gains under online gravity compensation whose linearised loop equals that of
/// `g` designed with gravity at q_d (docs/control.md, Sec. 8): with g(q) measured in tau_d,
/// theta_d and tau_ff the motor sees an extra (1 + kt + kp / k_phi) gamma Delta q, which
/// changes only the constant coefficient of (12)'s closed-loop quartic, from
/// (k_phi + gamma) kp + k_phi gamma (1 + kt) to kp k_phi. Keeping A = kp + (1 + kt) k_phi
/// (the s^2 coefficient) and matching the constant gives kp = kp' + gamma A / k_phi; kd and
/// ks are unchanged. Exact without spring damping.
#[inline]
pub(crate) fn online_gravity_gains(g: &Gains, k_phi: f64, gamma: f64) -> Gains {
    let a = g.kp + (1.0 + g.kt) * k_phi;
    let kp = g.kp + gamma * a / k_phi;
    Gains {
        kp,
        kd: g.kd,
        kt: (a - kp) / k_phi - 1.0,
        ks: g.ks,
    }
}

/// Gains designed on a mode scaled to the joint-equivalent inertia `m` (kg m^2) in the
/// mass-normalised units of the modal law: kp and kd over m, kt and ks unchanged (the
/// single joint's design is invariant under a common scale of J_theta, J_q, k_phi, dg/dq).
#[inline]
fn modal_units(g: &Gains, m: f64) -> Gains {
    Gains {
        kp: g.kp / m,
        kd: g.kd / m,
        kt: g.kt,
        ks: g.ks,
    }
}

/// A fast test that every measured and reference value of the joints is finite, without
/// a branch per value: s * 0 is 0 for a finite sum s and NaN otherwise. A non-finite value
/// makes its sum non-finite, so `true` means all are finite; `false` (also when a sum of
/// finite values overflows) sends the step to `check_inputs`, which names the bad value.
#[inline]
fn inputs_finite(meas: &RobotMeasurement<'_>, reference: &[ReferenceSample]) -> bool {
    let mut zero = 0.0;
    for (i, r) in reference.iter().enumerate() {
        let m = joint_measurement(meas, i);
        zero += (m.theta + m.dtheta + m.q + m.dq + m.sigma) * 0.0
            + (r.q + r.dq + r.ddq + r.d3q + r.d4q) * 0.0;
    }
    zero == 0.0
}

/// Joint `i`'s single-joint measurement.
#[inline]
fn joint_measurement(meas: &RobotMeasurement<'_>, i: usize) -> Measurement {
    Measurement {
        t: meas.t,
        theta: meas.theta[i],
        dtheta: meas.dtheta[i],
        q: meas.q[i],
        dq: meas.dq[i],
        sigma: meas.sigma[i],
        dsigma: 0.0,
    }
}

impl RobotStateFeedback {
    /// The step's checks of the measurement and reference; q_d into `self.q`.
    fn begin(&mut self, meas: &RobotMeasurement<'_>, reference: &[ReferenceSample]) -> Result<()> {
        if !inputs_finite(meas, reference) {
            // name the first non-finite value as the single joint does
            for (i, r) in reference.iter().enumerate() {
                check_inputs(&joint_measurement(meas, i), r)?;
            }
        }
        for (i, r) in reference.iter().enumerate() {
            self.q[i] = r.q;
        }
        Ok(())
    }

    /// (12) on the rigid-body inputs of this step (own or given).
    fn law(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        let n = self.robot.n();
        let full = self.config.feed_forward == FeedForward::Full;
        for (i, r) in reference.iter().enumerate().take(n) {
            let joint = self.robot.transmissions()[i].joint();
            // (13) generalised: rigid-body torque along q_d, gravity where configured.
            let (tau_d, dtau_d, ddtau_d) = if full && self.external {
                (self.tau[1][i], self.tau_rates[0][i], self.tau_rates[1][i])
            } else if full {
                let (m, z, p) = (self.tau[0][i], self.tau[1][i], self.tau[2][i]);
                (
                    z - self.g_d[i] + self.g_now[i],
                    (p - m) / (2.0 * EPS),
                    (p - 2.0 * z + m) / (EPS * EPS),
                )
            } else {
                (self.g_now[i], 0.0, 0.0)
            };
            let sigma_d = match &self.total {
                Some((k_tot, ratio)) => {
                    total_stiffness_preset(joint.element(), tau_d, k_tot[i], *ratio)?
                }
                None => self.sigma[i],
            };
            self.sigma_d[i] = sigma_d;
            let bracket = match self.brackets[i] {
                Some(b) if b.sigma() == sigma_d => b,
                _ => DeflectionBracket::new(joint.element(), sigma_d)?,
            };
            self.brackets[i] = Some(bracket);
            let phi_d = bracket.deflection(joint.element(), tau_d)?;
            let (k_d, theta_d, dtheta_d, ddtheta_d) =
                motor_reference(joint, r, sigma_d, phi_d, dtau_d, ddtau_d);
            self.nominal[i] = Nominal {
                tau_d,
                dtau_d,
                ddtau_d,
                phi_d,
                k_phi_d: k_d,
                theta_d,
                dtheta_d,
                ddtheta_d,
                tau_ff: joint.inertias().j_theta * ddtheta_d + tau_d,
            };
            let (tau_hat, taudot_hat, k_meas) =
                torque_estimate(joint, &joint_measurement(meas, i), k_d)?;
            self.tau_hat[i] = tau_hat;
            self.taudot_hat[i] = taudot_hat;
            self.k_sched[i] = match self.config.schedule_on {
                ScheduleOn::Measured => k_meas,
                ScheduleOn::Nominal => k_d,
            };
        }
        match self.config.structure {
            GainStructure::Decentralised => self.decentralised_law(meas, cmd)?,
            GainStructure::Modal => self.modal_law(meas, cmd)?,
        }
        for i in 0..n {
            let joint = self.robot.transmissions()[i].joint();
            let tmax = joint.tau_theta_max();
            cmd.tau_theta[i] = finite("tau_theta", cmd.tau_theta[i])?.clamp(-tmax, tmax);
            cmd.sigma_d[i] = self.sigma_d[i];
            cmd.tau_d[i] = self.nominal[i].tau_d;
        }
        Ok(())
    }
}

impl RobotController for RobotStateFeedback {
    fn step(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        self.begin(meas, reference)?;
        self.external = false;
        self.rigid_inputs(meas, reference)?;
        self.law(meas, reference, cmd)
    }

    /// M(q), g(q_d), dg/dq(q_d) and tau_d with its derivatives from `terms`; gravity is
    /// compensated at q_d (online compensation, which needs g(q), is not available here).
    fn step_with_terms(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        terms: &RigidTerms<'_>,
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        terms.check(self.robot.n())?;
        if self.config.gravity == GravityCompensation::Online {
            return Err(VsaError::Invalid {
                name: "terms",
                value: 0.0,
                valid: "online gravity compensation needs g(q): step with the robot's own terms",
            });
        }
        self.begin(meas, reference)?;
        self.external = true;
        self.external_inputs(terms);
        self.law(meas, reference, cmd)
    }

    fn reset(&mut self) {
        for s in &mut self.schedulers {
            s.reset();
        }
    }
}

#[cfg(test)]
mod tests;
