//! Collision detection on the observer's residual: an optional band-pass, then a threshold
//! per joint; the first crossing gives the time, the joint and the sign.
//!
//! Threshold rule ([`auto_threshold`]): on a collision-free calibration run of the same
//! motion, threshold_i = max(`RMS_FACTOR` rms_i, `PEAK_FACTOR` peak_i, `THRESHOLD_FLOOR`),
//! with rms_i and peak_i the RMS and the largest |r_i| (after the band-pass): a multiple of
//! the RMS against noise, a margin over the worst model error seen, and a floor so that
//! an exact noise-free model does not trip on rounding.

use crate::error::{finite, positive, Result, VsaError};

/// Multiple of the calibration RMS in the automatic threshold.
pub const RMS_FACTOR: f64 = 6.0;
/// Multiple of the calibration peak |r| in the automatic threshold.
pub const PEAK_FACTOR: f64 = 1.5;
/// Smallest automatic threshold (N m).
pub const THRESHOLD_FLOOR: f64 = 0.05;

/// A first-order band-pass on r (Tustin at the control rate): a high-pass at `low_hz`
/// against slow model error during motion (0 = none) and a low-pass at `high_hz` against
/// noise (infinite = none).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BandPass {
    /// High-pass corner (Hz, >= 0; 0 = no high-pass).
    pub low_hz: f64,
    /// Low-pass corner (Hz, > low_hz; infinite = no low-pass).
    pub high_hz: f64,
}

impl BandPass {
    /// Checks the corners.
    pub fn validate(&self) -> Result<()> {
        if !(self.low_hz >= 0.0 && self.low_hz.is_finite()) {
            return Err(VsaError::OutOfRange {
                name: "band-pass low_hz",
                value: self.low_hz,
                min: 0.0,
                max: f64::MAX,
            });
        }
        if self.high_hz.partial_cmp(&self.low_hz) != Some(std::cmp::Ordering::Greater) {
            return Err(VsaError::OutOfRange {
                name: "band-pass high_hz",
                value: self.high_hz,
                min: self.low_hz,
                max: f64::INFINITY,
            });
        }
        Ok(())
    }
}

/// A detected collision.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    /// Time of the first sample above the threshold (s).
    pub t: f64,
    /// The joint whose |r_i| / threshold_i is largest then.
    pub joint: usize,
    /// The sign of that joint's (filtered) residual, +1 or -1.
    pub sign: f64,
    /// That joint's filtered residual then (N m).
    pub residual: f64,
}

/// Thresholds (and an optional band-pass) on the residual; keeps the first detection.
#[derive(Clone, Debug)]
pub struct Detector {
    threshold: Vec<f64>,
    band: Option<BandPass>,
    x_prev: Vec<f64>,
    hp: Vec<f64>,
    lp: Vec<f64>,
    filtered: Vec<f64>,
    t_prev: f64,
    started: bool,
    detection: Option<Detection>,
    peak_ratio: f64,
}

impl Detector {
    /// `threshold`: per joint (N m, > 0; infinite = never), `band`: optional band-pass.
    pub fn new(threshold: &[f64], band: Option<BandPass>) -> Result<Self> {
        for &t in threshold {
            if t.is_nan() {
                return Err(VsaError::NonFinite {
                    name: "threshold",
                    value: t,
                });
            }
            positive("threshold", t)
                .or_else(|e| if t == f64::INFINITY { Ok(t) } else { Err(e) })?;
        }
        if let Some(b) = band {
            b.validate()?;
        }
        let n = threshold.len();
        Ok(Self {
            threshold: threshold.to_vec(),
            band,
            x_prev: vec![0.0; n],
            hp: vec![0.0; n],
            lp: vec![0.0; n],
            filtered: vec![0.0; n],
            t_prev: 0.0,
            started: false,
            detection: None,
            peak_ratio: 0.0,
        })
    }

    /// The thresholds (N m).
    pub fn threshold(&self) -> &[f64] {
        &self.threshold
    }
    /// Replaces the thresholds (same rules as [`Self::new`]), e.g. after a calibration.
    pub fn set_threshold(&mut self, threshold: &[f64]) -> Result<()> {
        let fresh = Self::new(threshold, self.band)?;
        if threshold.len() != self.threshold.len() {
            return Err(VsaError::Invalid {
                name: "threshold",
                value: threshold.len() as f64,
                valid: "one threshold per joint",
            });
        }
        self.threshold.copy_from_slice(&fresh.threshold);
        Ok(())
    }
    /// The band-pass, if any.
    pub fn band(&self) -> Option<BandPass> {
        self.band
    }
    /// The residual after the band-pass at the last update (N m).
    pub fn filtered(&self) -> &[f64] {
        &self.filtered
    }
    /// The first detection since the last reset.
    pub fn detection(&self) -> Option<Detection> {
        self.detection
    }

    /// The largest |filtered r_i| / threshold_i since the last reset (the margin left).
    pub fn peak_ratio(&self) -> f64 {
        self.peak_ratio
    }

    /// Forgets the filters, the detection and the peak ratio.
    pub fn reset(&mut self) {
        self.started = false;
        self.peak_ratio = 0.0;
        self.detection = None;
        self.filtered.fill(0.0);
    }

    /// Filters `r` at time `t`, checks the thresholds; returns true on the sample that
    /// first crosses one. Allocation-free.
    pub fn update(&mut self, t: f64, r: &[f64]) -> Result<bool> {
        let n = self.threshold.len();
        if r.len() != n {
            return Err(VsaError::Invalid {
                name: "residual",
                value: r.len() as f64,
                valid: "one residual per joint",
            });
        }
        let dt = t - self.t_prev;
        let first = !self.started;
        self.started = true;
        self.t_prev = t;
        for (i, &x) in r.iter().enumerate() {
            let x = finite("observer residual", x)?;
            let y = match self.band {
                None => x,
                Some(_) if first => {
                    (self.x_prev[i], self.hp[i], self.lp[i]) = (x, 0.0, 0.0);
                    0.0
                }
                Some(b) => {
                    let w = 2.0 / dt;
                    let hp = if b.low_hz > 0.0 {
                        let o = 2.0 * std::f64::consts::PI * b.low_hz;
                        (w * (x - self.x_prev[i]) + (w - o) * self.hp[i]) / (w + o)
                    } else {
                        x
                    };
                    let lp = if b.high_hz.is_finite() {
                        let o = 2.0 * std::f64::consts::PI * b.high_hz;
                        let hp_prev = if b.low_hz > 0.0 {
                            self.hp[i]
                        } else {
                            self.x_prev[i]
                        };
                        (o * (hp + hp_prev) + (w - o) * self.lp[i]) / (w + o)
                    } else {
                        hp
                    };
                    (self.x_prev[i], self.hp[i], self.lp[i]) = (x, hp, lp);
                    lp
                }
            };
            self.filtered[i] = y;
        }
        for (y, t) in self.filtered.iter().zip(&self.threshold) {
            self.peak_ratio = self.peak_ratio.max(y.abs() / t);
        }
        if self.detection.is_some() {
            return Ok(false);
        }
        let mut best: Option<(usize, f64)> = None;
        for i in 0..n {
            let ratio = self.filtered[i].abs() / self.threshold[i];
            if ratio > 1.0 && best.is_none_or(|(_, b)| ratio > b) {
                best = Some((i, ratio));
            }
        }
        if let Some((joint, _)) = best {
            let residual = self.filtered[joint];
            self.detection = Some(Detection {
                t,
                joint,
                sign: if residual >= 0.0 { 1.0 } else { -1.0 },
                residual,
            });
            return Ok(true);
        }
        Ok(false)
    }
}

/// Running RMS and peak of |r_i| over a calibration run.
#[derive(Clone, Debug, Default)]
pub struct ResidualStats {
    sum_sq: Vec<f64>,
    peak: Vec<f64>,
    count: usize,
}

impl ResidualStats {
    /// Statistics for `n` joints.
    pub fn new(n: usize) -> Self {
        Self {
            sum_sq: vec![0.0; n],
            peak: vec![0.0; n],
            count: 0,
        }
    }
    /// Adds one sample.
    pub fn add(&mut self, r: &[f64]) {
        for (i, &x) in r.iter().enumerate() {
            self.sum_sq[i] += x * x;
            self.peak[i] = self.peak[i].max(x.abs());
        }
        self.count += 1;
    }
    /// RMS of joint i (N m).
    pub fn rms(&self, i: usize) -> f64 {
        (self.sum_sq[i] / self.count.max(1) as f64).sqrt()
    }
    /// Peak |r_i| (N m).
    pub fn peak(&self, i: usize) -> f64 {
        self.peak[i]
    }
    /// Number of samples.
    pub fn count(&self) -> usize {
        self.count
    }
    /// Forgets every sample (no allocation).
    pub fn clear(&mut self) {
        self.sum_sq.fill(0.0);
        self.peak.fill(0.0);
        self.count = 0;
    }
}

/// The documented threshold rule (module docs) from calibration statistics.
pub fn auto_threshold(stats: &ResidualStats, out: &mut [f64]) {
    for (i, t) in out.iter_mut().enumerate() {
        *t = (RMS_FACTOR * stats.rms(i))
            .max(PEAK_FACTOR * stats.peak(i))
            .max(THRESHOLD_FLOOR);
    }
}
