//! A robot controller watched by the momentum observer: the observer and the detector run
//! on every measurement, and once a collision is detected the reaction takes over from the
//! next control step (the command of the detecting step is the controller's own).

use super::detect::{auto_threshold, BandPass, Detection, Detector, ResidualStats};
use super::momentum::MomentumObserver;
use crate::controller::ReferenceSample;
use crate::error::{finite, positive, Result, VsaError};
use crate::robot::{
    simulate_robot, Robot, RobotCommand, RobotController, RobotData, RobotMeasurement,
    RobotScenario,
};
use crate::sim::{ExternalTorque, SimConfig};

/// What to do once a collision is detected.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Reaction {
    /// Detect only.
    #[default]
    None,
    /// Command every adjuster to its softest preset (the plant's adjuster model moves it at
    /// its own speed limit); the motor command is the controller's.
    Stiffness,
    /// Gravity compensation only: tau_theta = g(q) at the measured q, the motor PD off.
    Float,
    /// Move every link reference by `distance` (rad, > 0) times r / max |r| at detection,
    /// away from the obstacle (the residual points along the external torque), and hold it.
    Retract {
        /// Largest reference step (rad, > 0).
        distance: f64,
    },
}

impl Reaction {
    /// Default retract distance (rad).
    pub const DEFAULT_RETRACT: f64 = 0.1;

    /// Checks the parameters.
    pub fn validate(&self) -> Result<()> {
        if let Reaction::Retract { distance } = *self {
            positive("retract distance", distance)?;
        }
        Ok(())
    }
    /// Its name: none, stiffness, float or retract.
    pub fn name(&self) -> &'static str {
        match self {
            Reaction::None => "none",
            Reaction::Stiffness => "stiffness",
            Reaction::Float => "float",
            Reaction::Retract { .. } => "retract",
        }
    }
}

/// Where the observer's tau_J comes from (issue 30 item 1).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum TorqueSource {
    /// The spring torque from the measured deflection and adjuster through the nominal
    /// element and end stop (no torque sensor; paper Sec. V.B).
    #[default]
    Deflection,
    /// A joint-torque sensor: the robot simulator's plant joint torque
    /// ([`crate::dynamics::Plant::joint_torque`] at the true state: the true element, end
    /// stop and deflection damping), written through
    /// [`RobotController::joint_torque_sensor`] before each step. The test bed's sensor
    /// noise has no torque channel, so the reading is exact.
    Sensor,
}

impl TorqueSource {
    /// Its name: deflection or sensor.
    pub fn name(&self) -> &'static str {
        match self {
            TorqueSource::Deflection => "deflection",
            TorqueSource::Sensor => "sensor",
        }
    }
    /// Parses a name of [`Self::name`].
    pub fn parse(s: &str) -> Option<Self> {
        match s {
            "deflection" => Some(TorqueSource::Deflection),
            "sensor" => Some(TorqueSource::Sensor),
            _ => None,
        }
    }
}

/// Observer settings: K_O and the thresholds per joint, an optional band-pass, the reaction.
#[derive(Clone, Debug, PartialEq)]
pub struct ObserverSettings {
    /// K_O per joint (1/s, > 0).
    pub gain: Vec<f64>,
    /// Detection threshold per joint (N m, > 0; infinite: never), or set by a calibration.
    pub threshold: Vec<f64>,
    /// Optional band-pass on r before the threshold.
    pub band: Option<BandPass>,
    /// The reaction.
    pub reaction: Reaction,
}

impl ObserverSettings {
    /// Default K_O (1/s): a 20 ms time constant, fast enough for a 10 ms detection of a
    /// 20 N m impact at a threshold of a few N m, slow enough to average 1 kHz noise.
    pub const DEFAULT_GAIN: f64 = 50.0;
}

/// The residual of every control step: times and r per joint, in buffers reserved up
/// front (a full log stops recording, it never reallocates).
#[derive(Clone, Debug, Default)]
pub struct ResidualLog {
    /// Control instants (s).
    pub t: Vec<f64>,
    /// r_i at those instants (N m), one column per joint.
    pub r: Vec<Vec<f64>>,
    /// r_i after the band-pass at those instants (N m), one column per joint; empty
    /// without a band-pass.
    pub filtered: Vec<Vec<f64>>,
}

/// `inner` under the momentum observer (see the module docs).
#[derive(Clone, Debug)]
pub struct ObservedController<C> {
    inner: C,
    observer: MomentumObserver,
    detector: Detector,
    reaction: Reaction,
    softest: Vec<f64>,
    tau_max: Vec<f64>,
    reacting: bool,
    retract: Vec<ReferenceSample>,
    log: ResidualLog,
    stats: Option<ResidualStats>,
    torque: TorqueSource,
    tau_sensor: Vec<f64>,
}

impl<C: RobotController> ObservedController<C> {
    /// Wraps `inner` for `robot`; `log_capacity`: control steps of residual to keep.
    pub fn new(
        robot: &Robot,
        inner: C,
        settings: &ObserverSettings,
        log_capacity: usize,
    ) -> Result<Self> {
        let n = robot.n();
        if settings.threshold.len() != n {
            return Err(VsaError::Invalid {
                name: "threshold",
                value: settings.threshold.len() as f64,
                valid: "one threshold (N m) per joint",
            });
        }
        settings.reaction.validate()?;
        let softest = robot
            .transmissions()
            .iter()
            .map(|p| softest_preset(p.joint().element()))
            .collect();
        let mut log = ResidualLog::default();
        reserve(&mut log.t, log_capacity)?;
        for _ in 0..n {
            let mut c = Vec::new();
            reserve(&mut c, log_capacity)?;
            log.r.push(c);
            if settings.band.is_some() {
                let mut c = Vec::new();
                reserve(&mut c, log_capacity)?;
                log.filtered.push(c);
            }
        }
        Ok(Self {
            inner,
            observer: MomentumObserver::new(robot, &settings.gain)?,
            detector: Detector::new(&settings.threshold, settings.band)?,
            reaction: settings.reaction,
            softest,
            tau_max: robot
                .transmissions()
                .iter()
                .map(|p| p.joint().tau_theta_max())
                .collect(),
            reacting: false,
            retract: vec![ReferenceSample::default(); n],
            log,
            stats: None,
            torque: TorqueSource::Deflection,
            tau_sensor: vec![0.0; n],
        })
    }

    /// The observer.
    pub fn observer(&self) -> &MomentumObserver {
        &self.observer
    }
    /// The detector (thresholds, filtered residual, detection).
    pub fn detector(&self) -> &Detector {
        &self.detector
    }
    /// The first detection of the last run.
    pub fn detection(&self) -> Option<Detection> {
        self.detector.detection()
    }
    /// The residual of the last run, one sample per control step.
    pub fn log(&self) -> &ResidualLog {
        &self.log
    }
    /// The adjuster preset the `stiffness` reaction commands, per joint.
    pub fn softest(&self) -> &[f64] {
        &self.softest
    }
    /// Sets where tau_J comes from (default [`TorqueSource::Deflection`]).
    pub fn set_torque_source(&mut self, torque: TorqueSource) {
        self.torque = torque;
    }
    /// [`Self::set_torque_source`], by value.
    pub fn with_torque_source(mut self, torque: TorqueSource) -> Self {
        self.torque = torque;
        self
    }
    /// Where tau_J comes from.
    pub fn torque_source(&self) -> TorqueSource {
        self.torque
    }
    /// The wrapped controller.
    pub fn inner(&self) -> &C {
        &self.inner
    }

    /// Runs `scenario` without its external torques and with no reaction, and sets every
    /// threshold by the rule of [`super::detect`] from the residual's RMS and peak.
    /// Returns the thresholds.
    pub fn calibrate(
        &mut self,
        robot: &Robot,
        data: &mut RobotData,
        scenario: &RobotScenario,
        config: &SimConfig,
    ) -> Result<&[f64]> {
        let mut free = scenario.clone();
        free.disturbances.fill(ExternalTorque::None);
        let n = robot.n();
        let (reaction, threshold) = (self.reaction, self.detector.threshold().to_vec());
        self.reaction = Reaction::None;
        self.detector.set_threshold(&vec![f64::INFINITY; n])?;
        self.stats = Some(ResidualStats::new(n));
        let run = simulate_robot(robot, data, self, &free, config);
        let stats = self.stats.take().unwrap_or_default();
        self.reaction = reaction;
        let result = run?;
        if let Some(e) = result.error {
            self.detector.set_threshold(&threshold)?;
            return Err(e);
        }
        let mut t = vec![0.0; n];
        auto_threshold(&stats, &mut t);
        self.detector.set_threshold(&t)?;
        Ok(self.detector.threshold())
    }
}

fn reserve(v: &mut Vec<f64>, n: usize) -> Result<()> {
    v.try_reserve_exact(n).map_err(|_| VsaError::Invalid {
        name: "memory",
        value: n as f64,
        valid: "the residual log could not be allocated",
    })
}

/// The adjuster preset of least stiffness at zero deflection (the range's ends, the
/// elements' stiffness being monotonic in sigma).
pub fn softest_preset(el: &crate::elastic::ElasticElement) -> f64 {
    let (lo, hi) = el.sigma_range();
    if el.eval(0.0, lo).k_phi <= el.eval(0.0, hi).k_phi {
        lo
    } else {
        hi
    }
}

impl<C: RobotController> RobotController for ObservedController<C> {
    fn step(
        &mut self,
        meas: &RobotMeasurement<'_>,
        reference: &[ReferenceSample],
        cmd: &mut RobotCommand,
    ) -> Result<()> {
        let r = match self.torque {
            TorqueSource::Deflection => self.observer.step(meas)?,
            TorqueSource::Sensor => self.observer.step_with_torque(meas, &self.tau_sensor)?,
        };
        let fresh = self.detector.update(meas.t, r)?;
        if let Some(s) = self.stats.as_mut() {
            s.add(self.detector.filtered());
        }
        if self.log.t.len() < self.log.t.capacity() {
            self.log.t.push(meas.t);
            for (c, &v) in self.log.r.iter_mut().zip(r) {
                c.push(v);
            }
            for (c, &v) in self.log.filtered.iter_mut().zip(self.detector.filtered()) {
                c.push(v);
            }
        }
        match (self.reacting, self.reaction) {
            (false, _) | (true, Reaction::None) => self.inner.step(meas, reference, cmd)?,
            (true, Reaction::Stiffness) => {
                self.inner.step(meas, reference, cmd)?;
                cmd.sigma_d.copy_from_slice(&self.softest);
            }
            (true, Reaction::Float) => {
                self.inner.step(meas, reference, cmd)?;
                for (i, &g) in self.observer.gravity().iter().enumerate() {
                    cmd.tau_theta[i] =
                        finite("tau_theta", g)?.clamp(-self.tau_max[i], self.tau_max[i]);
                    cmd.tau_d[i] = g;
                    cmd.theta_d[i] = meas.theta[i];
                }
            }
            (true, Reaction::Retract { .. }) => self.inner.step(meas, &self.retract, cmd)?,
        }
        if fresh && !self.reacting {
            self.reacting = true;
            if let Reaction::Retract { distance } = self.reaction {
                let r = self.detector.filtered();
                let scale = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for (i, s) in self.retract.iter_mut().enumerate() {
                    *s = ReferenceSample {
                        q: meas.q[i] + distance * r[i] / scale,
                        ..ReferenceSample::default()
                    };
                }
            }
        }
        Ok(())
    }

    fn joint_torque_sensor(&mut self) -> Option<&mut [f64]> {
        match self.torque {
            TorqueSource::Deflection => None,
            TorqueSource::Sensor => Some(&mut self.tau_sensor),
        }
    }

    fn reset(&mut self) {
        self.inner.reset();
        self.observer.reset();
        self.detector.reset();
        self.reacting = false;
        self.log.t.clear();
        for c in self.log.r.iter_mut().chain(self.log.filtered.iter_mut()) {
            c.clear();
        }
    }
}
