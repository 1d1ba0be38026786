//! Box bounds `k_min <= k_i <= k_max`, i in (p, d, t, s), of the gain optimisation (14).

use crate::controller::Gains;
use crate::error::{Result, VsaError};

/// Validated gain bounds. A lower bound may be `-inf`, an upper bound `+inf`; neither NaN.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainBounds {
    min: Gains,
    max: Gains,
}

impl Default for GainBounds {
    /// kp, kd, ks >= 0, kt >= -1 (no net positive torque feedback), no upper bounds.
    fn default() -> Self {
        Self {
            min: Gains {
                kp: 0.0,
                kd: 0.0,
                kt: -1.0,
                ks: 0.0,
            },
            max: Gains {
                kp: f64::INFINITY,
                kd: f64::INFINITY,
                kt: f64::INFINITY,
                ks: f64::INFINITY,
            },
        }
    }
}

pub(crate) fn to_array(g: &Gains) -> [f64; 4] {
    [g.kp, g.kd, g.kt, g.ks]
}

pub(crate) fn from_array(a: [f64; 4]) -> Gains {
    Gains {
        kp: a[0],
        kd: a[1],
        kt: a[2],
        ks: a[3],
    }
}

const MIN_NAMES: [&str; 4] = ["kp_min", "kd_min", "kt_min", "ks_min"];
const MAX_NAMES: [&str; 4] = ["kp_max", "kd_max", "kt_max", "ks_max"];

impl GainBounds {
    /// `min`, `max`: bounds on kp (N m/rad), kd (N m s/rad), kt (1), ks (s). Each lower
    /// bound finite or `-inf`, each upper bound finite or `+inf`, `min <= max`.
    pub fn new(min: Gains, max: Gains) -> Result<Self> {
        let (lo, hi) = (to_array(&min), to_array(&max));
        for i in 0..4 {
            if lo[i].is_nan() || lo[i] == f64::INFINITY {
                return Err(VsaError::NonFinite {
                    name: MIN_NAMES[i],
                    value: lo[i],
                });
            }
            if hi[i].is_nan() || hi[i] == f64::NEG_INFINITY {
                return Err(VsaError::NonFinite {
                    name: MAX_NAMES[i],
                    value: hi[i],
                });
            }
            if lo[i] > hi[i] {
                return Err(VsaError::OutOfRange {
                    name: MIN_NAMES[i],
                    value: lo[i],
                    min: f64::NEG_INFINITY,
                    max: hi[i],
                });
            }
        }
        Ok(Self { min, max })
    }
    /// Lower bounds.
    pub fn min(&self) -> Gains {
        self.min
    }
    /// Upper bounds.
    pub fn max(&self) -> Gains {
        self.max
    }
    /// True when every gain lies inside the box.
    pub fn contains(&self, g: &Gains) -> bool {
        let (v, lo, hi) = (to_array(g), to_array(&self.min), to_array(&self.max));
        (0..4).all(|i| v[i].is_finite() && v[i] >= lo[i] && v[i] <= hi[i])
    }
    /// The nearest point of the box (non-finite components are first replaced by 0), so the
    /// result is always finite and inside.
    pub fn clip(&self, g: &Gains) -> Gains {
        let (mut v, lo, hi) = (to_array(g), to_array(&self.min), to_array(&self.max));
        for i in 0..4 {
            let x = if v[i].is_finite() { v[i] } else { 0.0 };
            v[i] = x.clamp(lo[i], hi[i]);
        }
        from_array(v)
    }
    /// True when some gain sits on a finite bound (within a relative 1e-12).
    pub fn on_bound(&self, g: &Gains) -> bool {
        let (v, lo, hi) = (to_array(g), to_array(&self.min), to_array(&self.max));
        (0..4).any(|i| {
            let tol = 1e-12 * v[i].abs().max(1e-300);
            (lo[i].is_finite() && v[i] - lo[i] <= tol) || (hi[i].is_finite() && hi[i] - v[i] <= tol)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_and_clip() {
        let lo = Gains {
            kp: 0.0,
            kd: 0.0,
            kt: -0.5,
            ks: 0.0,
        };
        let hi = Gains {
            kp: 10.0,
            kd: 1.0,
            kt: 2.0,
            ks: 0.1,
        };
        let b = GainBounds::new(lo, hi).unwrap();
        let c = b.clip(&Gains {
            kp: f64::NAN,
            kd: 5.0,
            kt: -3.0,
            ks: f64::INFINITY,
        });
        assert_eq!(
            c,
            Gains {
                kp: 0.0,
                kd: 1.0,
                kt: -0.5,
                ks: 0.0
            }
        );
        assert!(b.contains(&c) && b.on_bound(&c));
        assert!(matches!(
            GainBounds::new(hi, lo),
            Err(VsaError::OutOfRange { name: "kp_min", .. })
        ));
        let mut bad = lo;
        bad.ks = f64::NAN;
        assert!(matches!(
            GainBounds::new(bad, hi),
            Err(VsaError::NonFinite { name: "ks_min", .. })
        ));
        let mut bad = hi;
        bad.kd = f64::NEG_INFINITY;
        assert!(matches!(
            GainBounds::new(lo, bad),
            Err(VsaError::NonFinite { name: "kd_max", .. })
        ));
    }
}
