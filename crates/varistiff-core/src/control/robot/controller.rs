//! The interface between the robot simulator (or a real-time loop) and a robot controller,
//! and the baselines: zero torque and a decentralised motor PD with gravity through the
//! springs. Controllers write into a preallocated [`RobotCommand`]: no allocation in `step`.

use crate::controller::ReferenceSample;
use crate::error::{finite, in_range, Result, VsaError};
use crate::preset::deflection_for_torque;
use crate::rigid::{gravity_torque, RigidBodyData};
use crate::robot::Robot;

/// What a robot controller measures at one control instant; every slice is n long.
#[derive(Clone, Copy, Debug)]
pub struct RobotMeasurement<'a> {
    /// Time (s).
    pub t: f64,
    /// Motor positions theta (rad, link side of the gears).
    pub theta: &'a [f64],
    /// Motor velocities (rad/s).
    pub dtheta: &'a [f64],
    /// Link positions q (rad).
    pub q: &'a [f64],
    /// Link velocities (rad/s).
    pub dq: &'a [f64],
    /// Adjuster positions sigma (element units).
    pub sigma: &'a [f64],
}

/// A robot controller's command for the next control period (zero-order hold), per joint.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotCommand {
    /// Motor torques tau_theta (N m).
    pub tau_theta: Vec<f64>,
    /// Adjuster set-points sigma_d.
    pub sigma_d: Vec<f64>,
    /// Desired motor positions theta_d (rad), for logging.
    pub theta_d: Vec<f64>,
    /// Desired joint torques tau_d (N m), for logging.
    pub tau_d: Vec<f64>,
}

impl RobotCommand {
    /// A zero command for `n` joints.
    pub fn zeros(n: usize) -> Self {
        Self {
            tau_theta: vec![0.0; n],
            sigma_d: vec![0.0; n],
            theta_d: vec![0.0; n],
            tau_d: vec![0.0; n],
        }
    }
}

/// The rigid-body terms a robot controller takes from outside (e.g. a physics engine's own
/// model of the links, MuJoCo's `mj_fullM` and `mj_rne`) instead of computing them from
/// its URDF model: [`RobotController::step_with_terms`]. Matrices row-major n x n, vectors
/// n. The convention is the robot's, `M(q) ddq + C(q, dq) dq + g(q) = tau`.
#[derive(Clone, Copy, Debug)]
pub struct RigidTerms<'a> {
    /// M(q) at the measured configuration (kg m^2).
    pub mass: &'a [f64],
    /// g(q_d), the generalised gravity at the reference (N m).
    pub gravity: &'a [f64],
    /// dg/dq at q_d, `[i * n + j] = dg_i/dq_j` (N m/rad).
    pub gravity_jacobian: &'a [f64],
    /// tau_d = M(q_d) ddq_d + C(q_d, dq_d) dq_d + g(q_d) (N m).
    pub tau_d: &'a [f64],
    /// d tau_d/dt along the reference (N m/s).
    pub dtau_d: &'a [f64],
    /// d^2 tau_d/dt^2 along the reference (N m/s^2).
    pub ddtau_d: &'a [f64],
}

impl RigidTerms<'_> {
    /// Every length against `n` joints and every value finite.
    pub fn check(&self, n: usize) -> Result<()> {
        let fields: [(&'static str, &[f64], usize); 6] = [
            ("mass", self.mass, n * n),
            ("gravity", self.gravity, n),
            ("gravity_jacobian", self.gravity_jacobian, n * n),
            ("tau_d", self.tau_d, n),
            ("dtau_d", self.dtau_d, n),
            ("ddtau_d", self.ddtau_d, n),
        ];
        for (name, values, len) in fields {
            if values.len() != len {
                return Err(VsaError::Invalid {
                    name,
                    value: values.len() as f64,
                    valid: "n values per vector, n x n per matrix (n = the robot's joints)",
                });
            }
            for &v in values {
                finite(name, v)?;
            }
        }
        Ok(())
    }
}

/// A robot controller run at a fixed control period.
pub trait RobotController {
    /// Writes the command for the period starting at `meas.t` into `cmd`; `reference`
    /// holds one sample per joint.
    fn step(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        cmd: &mut RobotCommand,
    ) -> Result<()>;
    /// The buffer of a joint-torque sensor (n long, N m) when the controller reads one:
    /// the robot simulator writes the plant's true joint torque
    /// ([`crate::dynamics::Plant::joint_torque`] at the true state) there before each
    /// [`Self::step`]. Default: `None` (no sensor, nothing written).
    fn joint_torque_sensor(&mut self) -> Option<&mut [f64]> {
        None
    }
    /// As [`Self::step`], with the rigid-body terms given (`terms`, checked) instead of
    /// computed from the controller's own model of the links. Controllers that use no
    /// rigid-body term ignore them; the default is an error (the controller cannot take
    /// them).
    fn step_with_terms(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        terms: &RigidTerms<'_>,
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        let _ = (meas, reference, terms, cmd);
        Err(VsaError::Invalid {
            name: "terms",
            value: 0.0,
            valid: "this controller computes its own rigid-body terms (use step)",
        })
    }
    /// Clears internal state before a new run.
    fn reset(&mut self) {}
}

/// One adjuster preset per joint, each inside its element's range.
pub(super) fn check_sigma(robot: &Robot, sigma: &[f64]) -> Result<()> {
    if sigma.len() != robot.n() {
        return Err(VsaError::Invalid {
            name: "sigma",
            value: sigma.len() as f64,
            valid: "one adjuster preset per joint",
        });
    }
    for (plant, &s) in robot.transmissions().iter().zip(sigma) {
        let (lo, hi) = plant.joint().element().sigma_range();
        in_range("sigma", s, lo, hi)?;
    }
    Ok(())
}

/// Zero motor torque, the adjusters held at their presets (the "none" controller).
#[derive(Clone, Debug)]
pub struct RobotOpenLoop {
    sigma: Vec<f64>,
}

impl RobotOpenLoop {
    /// `sigma`: one preset per joint, inside each element's range.
    pub fn new(robot: &Robot, sigma: &[f64]) -> Result<Self> {
        check_sigma(robot, sigma)?;
        Ok(Self {
            sigma: sigma.to_vec(),
        })
    }
}

impl RobotController for RobotOpenLoop {
    fn step_with_terms(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        terms: &RigidTerms<'_>,
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        terms.check(self.sigma.len())?;
        self.step(meas, reference, cmd)
    }

    fn step(
        &mut self,
        _meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        for (i, (&sigma, r)) in self.sigma.iter().zip(reference).enumerate() {
            cmd.tau_theta[i] = 0.0;
            cmd.sigma_d[i] = sigma;
            cmd.theta_d[i] = r.q;
            cmd.tau_d[i] = 0.0;
        }
        Ok(())
    }
}

/// Decentralised motor PD with gravity through the springs, joint by joint the single
/// joint's [`crate::control::MotorPd`]:
/// `tau_theta,i = g_i(q_d) + kp_i (theta_d,i - theta_i) + kd_i (dq_d,i - dtheta_i)`,
/// `theta_d,i = q_d,i + phi_i(g_i(q_d), sigma_i)` (the static equivalent: the arm rests at
/// q_d), clipped to each motor's limit. g(q_d) is the URDF's generalised gravity.
#[derive(Clone, Debug)]
pub struct RobotMotorPd {
    robot: Robot,
    rigid: RigidBodyData,
    kp: Vec<f64>,
    kd: Vec<f64>,
    sigma: Vec<f64>,
    q_d: Vec<f64>,
    g: Vec<f64>,
}

impl RobotMotorPd {
    /// Default motor position gain (N m/rad), the single joint's PD default.
    pub const DEFAULT_KP: f64 = 2000.0;
    /// Default motor velocity gain (N m s/rad).
    pub const DEFAULT_KD: f64 = 50.0;

    /// `kp` (N m/rad, >= 0), `kd` (N m s/rad, >= 0), `sigma` (element range): n each.
    pub fn new(robot: &Robot, kp: &[f64], kd: &[f64], sigma: &[f64]) -> Result<Self> {
        check_sigma(robot, sigma)?;
        let n = robot.n();
        if kp.len() != n || kd.len() != n {
            return Err(VsaError::Invalid {
                name: "kp",
                value: kp.len() as f64,
                valid: "one kp and one kd per joint",
            });
        }
        for (&p, &d) in kp.iter().zip(kd) {
            in_range("kp", p, 0.0, f64::MAX)?;
            in_range("kd", d, 0.0, f64::MAX)?;
        }
        Ok(Self {
            rigid: RigidBodyData::new(robot.rigid()),
            robot: robot.clone(),
            kp: kp.to_vec(),
            kd: kd.to_vec(),
            sigma: sigma.to_vec(),
            q_d: vec![0.0; n],
            g: vec![0.0; n],
        })
    }
}

impl RobotMotorPd {
    /// The law on g(q_d) in `self.g`.
    fn law(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        for (i, plant) in self.robot.transmissions().iter().enumerate() {
            let joint = plant.joint();
            let g = self.g[i];
            let theta_d =
                reference[i].q + deflection_for_torque(joint.element(), g, self.sigma[i])?;
            let theta = finite("theta", meas.theta[i])?;
            let dtheta = finite("dtheta", meas.dtheta[i])?;
            let tau = g + self.kp[i] * (theta_d - theta) + self.kd[i] * (reference[i].dq - dtheta);
            let tmax = joint.tau_theta_max();
            cmd.tau_theta[i] = finite("tau_theta", tau)?.clamp(-tmax, tmax);
            cmd.sigma_d[i] = self.sigma[i];
            cmd.theta_d[i] = theta_d;
            cmd.tau_d[i] = g;
        }
        Ok(())
    }
}

impl RobotController for RobotMotorPd {
    fn step(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        for (qd, r) in self.q_d.iter_mut().zip(reference) {
            *qd = finite("q_d", r.q)?;
        }
        gravity_torque(self.robot.rigid(), &mut self.rigid, &self.q_d, &mut self.g)?;
        self.law(meas, reference, cmd)
    }

    /// g(q_d) from `terms.gravity` (the PD uses no other term).
    fn step_with_terms(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        terms: &RigidTerms<'_>,
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        terms.check(self.robot.n())?;
        for r in reference {
            finite("q_d", r.q)?;
        }
        self.g.copy_from_slice(terms.gravity);
        self.law(meas, reference, cmd)
    }
}

/// A boxed controller is a controller (front ends pick one at run time and may wrap it,
/// e.g. in [`super::RobotDelayed`]).
impl<C: RobotController + ?Sized> RobotController for Box<C> {
    fn step(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        (**self).step(meas, reference, cmd)
    }
    fn step_with_terms(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        terms: &RigidTerms<'_>,
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        (**self).step_with_terms(meas, reference, terms, cmd)
    }
    fn joint_torque_sensor(&mut self) -> Option<&mut [f64]> {
        (**self).joint_torque_sensor()
    }
    fn reset(&mut self) {
        (**self).reset()
    }
}
