//! Cam lift from user samples: an even cubic interpolating spline.
//!
//! The user gives samples `(phi_i, f_i)`, `i = 0..n`, for `phi >= 0` with `phi_0 = 0` and
//! `f_0 = 0`. The spline is built on the even extension of the samples (knots
//! `-phi_n .. -phi_1, 0, phi_1 .. phi_n`, values mirrored) with not-a-knot end conditions at
//! `+-phi_n`. By symmetry the spline is even, so `f(0) = 0` and `f'(0) = 0` hold exactly.
//! A cubic spline is C2: the lift, its slope and its curvature are continuous, hence so are
//! the torque and the stiffness k_phi of the cam-roller element (paper eqs. (7), (10)).
//! `f'''` is piecewise constant (it jumps at the knots), so dk_phi/dphi jumps there too.
//!
//! Only the half `phi >= 0` is stored: on `[phi_i, phi_{i+1}]` the second derivative is
//! linear between the knot values `m_i`, `m_{i+1}`, and the symmetry gives at `phi = 0` the
//! condition `2 m_0 + m_1 = 6 (f_1 - f_0) / h_0^2` (from `m_{-1} = m_1`, `f_{-1} = f_1`).

use super::cam_profile::CamLift;
use crate::error::{finite, Result, VsaError};
use nalgebra::{DMatrix, DVector};

/// An even C2 cubic spline through samples of a cam lift (phi in rad, f in m).
#[derive(Clone, Debug, PartialEq)]
pub struct SplineProfile {
    /// Knots phi_0 = 0 < phi_1 < ... < phi_n (rad).
    knots: Vec<f64>,
    /// Values f_i at the knots (m).
    values: Vec<f64>,
    /// Second derivatives m_i at the knots (m/rad^2).
    curv: Vec<f64>,
}

impl SplineProfile {
    /// Builds the spline. Validation: at least 4 samples, equal lengths, all finite,
    /// `phi[0] = 0`, `phi` strictly increasing, `f[0] = 0`, `f` non-decreasing, and the
    /// resulting spline itself non-decreasing on `[0, phi_n]` (an interpolating cubic can
    /// overshoot between samples; such sample sets are rejected rather than silently
    /// producing a cam that pushes the wrong way).
    pub fn new(phi: &[f64], f: &[f64]) -> Result<Self> {
        if phi.len() < 4 {
            return Err(VsaError::Invalid {
                name: "phi_samples",
                value: phi.len() as f64,
                valid: "at least 4 samples are needed",
            });
        }
        if f.len() != phi.len() {
            return Err(VsaError::Invalid {
                name: "f_samples",
                value: f.len() as f64,
                valid: "must have as many samples as phi_samples",
            });
        }
        for (&p, &v) in phi.iter().zip(f) {
            finite("phi_samples", p)?;
            finite("f_samples", v)?;
        }
        if phi[0] != 0.0 {
            return Err(VsaError::Invalid {
                name: "phi_samples",
                value: phi[0],
                valid: "the first sample must be at phi = 0",
            });
        }
        if f[0] != 0.0 {
            return Err(VsaError::Invalid {
                name: "f_samples",
                value: f[0],
                valid: "the lift at phi = 0 must be 0",
            });
        }
        for w in phi.windows(2) {
            if w[1] <= w[0] {
                return Err(VsaError::Invalid {
                    name: "phi_samples",
                    value: w[1],
                    valid: "must be strictly increasing",
                });
            }
        }
        for w in f.windows(2) {
            if w[1] < w[0] {
                return Err(VsaError::Invalid {
                    name: "f_samples",
                    value: w[1],
                    valid: "must be non-decreasing (a centring cam)",
                });
            }
        }
        let curv = solve_curvatures(phi, f)?;
        let s = Self {
            knots: phi.to_vec(),
            values: f.to_vec(),
            curv,
        };
        s.check_monotone()?;
        Ok(s)
    }

    /// The last knot phi_n (rad): the profile is defined for |phi| <= phi_n.
    pub fn phi_end(&self) -> f64 {
        self.knots.last().copied().unwrap_or(0.0)
    }

    /// The sample knots (rad).
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// The lift samples at the knots (m).
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The second derivatives m_i at the knots (m/rad^2): with the knots and values they
    /// define the spline on each interval (the optimal control problem's CasADi lift is
    /// built from them).
    pub fn curvatures(&self) -> &[f64] {
        &self.curv
    }

    /// Index i of the interval [phi_i, phi_{i+1}] holding x >= 0 (clamped to the last one).
    #[inline]
    fn interval(&self, x: f64) -> usize {
        let n = self.knots.len();
        let i = self.knots.partition_point(|&k| k <= x);
        i.saturating_sub(1).min(n.saturating_sub(2))
    }

    /// Spline value and derivatives at `x >= 0` on interval `i`.
    #[inline]
    fn half(&self, i: usize, x: f64) -> CamLift {
        let (Some(&x0), Some(&x1), Some(&y0), Some(&y1), Some(&m0), Some(&m1)) = (
            self.knots.get(i),
            self.knots.get(i + 1),
            self.values.get(i),
            self.values.get(i + 1),
            self.curv.get(i),
            self.curv.get(i + 1),
        ) else {
            return CamLift {
                f: f64::NAN,
                df: f64::NAN,
                d2f: f64::NAN,
                d3f: f64::NAN,
            };
        };
        let h = x1 - x0;
        let a = (x1 - x) / h;
        let b = (x - x0) / h;
        let f = a * y0 + b * y1 + ((a * a * a - a) * m0 + (b * b * b - b) * m1) * h * h / 6.0;
        let df = (y1 - y0) / h + ((1.0 - 3.0 * a * a) * m0 + (3.0 * b * b - 1.0) * m1) * h / 6.0;
        let d2f = a * m0 + b * m1;
        let d3f = (m1 - m0) / h;
        CamLift { f, df, d2f, d3f }
    }

    /// Lift and derivatives at `phi` (even extension: odd derivatives change sign).
    #[inline]
    pub fn lift(&self, phi: f64) -> CamLift {
        let x = phi.abs();
        let c = self.half(self.interval(x), x);
        if x == 0.0 {
            // Odd derivatives of the even extension vanish at 0 (f''' jumps there; the
            // symmetric mean is 0). Set exactly rather than leaving rounding residue.
            return CamLift {
                f: 0.0,
                df: 0.0,
                d2f: c.d2f,
                d3f: 0.0,
            };
        }
        if phi < 0.0 {
            CamLift {
                f: c.f,
                df: -c.df,
                d2f: c.d2f,
                d3f: -c.d3f,
            }
        } else {
            c
        }
    }

    /// Rejects splines whose slope turns negative somewhere on [0, phi_n]: on each
    /// interval f' is a quadratic, checked at both ends and at its vertex.
    fn check_monotone(&self) -> Result<()> {
        let scale = self.values.last().copied().unwrap_or(0.0) / self.phi_end();
        let tol = -1e-12 * scale.abs();
        for i in 0..self.knots.len() - 1 {
            let (x0, x1) = (self.knots[i], self.knots[i + 1]);
            let (m0, m1) = (self.curv[i], self.curv[i + 1]);
            let mut cands = [x0, x1, x0];
            if m1 != m0 {
                // f'' = 0 where a m0 + b m1 = 0 with a + b = 1: b = m0 / (m0 - m1).
                let b = m0 / (m0 - m1);
                if (0.0..=1.0).contains(&b) {
                    cands[2] = x0 + b * (x1 - x0);
                }
            }
            for x in cands {
                let d = self.half(i, x).df;
                if d.is_nan() || d < tol {
                    return Err(VsaError::Invalid {
                        name: "f_samples",
                        value: x,
                        valid: "the spline through the samples must be non-decreasing; \
                                it overshoots near this phi (add samples or smooth them)",
                    });
                }
            }
        }
        Ok(())
    }
}

/// Knot curvatures m_0..m_n of the even not-a-knot spline (dense solve; n is small and
/// construction is off the hot path).
fn solve_curvatures(x: &[f64], y: &[f64]) -> Result<Vec<f64>> {
    let n = x.len() - 1; // number of intervals, >= 3
    let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let mut a = DMatrix::<f64>::zeros(n + 1, n + 1);
    let mut r = DVector::<f64>::zeros(n + 1);
    // Symmetry row at phi = 0: 2 m0 + m1 = 6 (y1 - y0) / h0^2.
    a[(0, 0)] = 2.0;
    a[(0, 1)] = 1.0;
    r[0] = 6.0 * (y[1] - y[0]) / (h[0] * h[0]);
    // Interior continuity of f'.
    for i in 1..n {
        a[(i, i - 1)] = h[i - 1];
        a[(i, i)] = 2.0 * (h[i - 1] + h[i]);
        a[(i, i + 1)] = h[i];
        r[i] = 6.0 * ((y[i + 1] - y[i]) / h[i] - (y[i] - y[i - 1]) / h[i - 1]);
    }
    // Not-a-knot at the end: f''' continuous at x_{n-1}.
    a[(n, n - 2)] = h[n - 1];
    a[(n, n - 1)] = -(h[n - 1] + h[n - 2]);
    a[(n, n)] = h[n - 2];
    let m = a.lu().solve(&r).ok_or(VsaError::Invalid {
        name: "phi_samples",
        value: n as f64,
        valid: "the spline system is singular for these samples",
    })?;
    if m.iter().any(|v| !v.is_finite()) {
        return Err(VsaError::Invalid {
            name: "phi_samples",
            value: n as f64,
            valid: "the spline system is ill-conditioned for these samples",
        });
    }
    Ok(m.iter().copied().collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parabola_samples() -> (Vec<f64>, Vec<f64>) {
        let phi: Vec<f64> = (0..8).map(|i| 0.05 * i as f64).collect();
        let f = phi
            .iter()
            .map(|p| 0.1 * p * p + 0.3 * p * p * p * p)
            .collect();
        (phi, f)
    }

    #[test]
    fn interpolates_and_is_even() {
        let (phi, f) = parabola_samples();
        let s = SplineProfile::new(&phi, &f).unwrap();
        for (p, v) in phi.iter().zip(&f) {
            assert!((s.lift(*p).f - v).abs() < 1e-15);
            assert!((s.lift(-*p).f - v).abs() < 1e-15);
        }
        assert_eq!(s.lift(0.0).df, 0.0);
        let x = 0.123;
        assert_eq!(s.lift(x).f, s.lift(-x).f);
        assert_eq!(s.lift(x).df, -s.lift(-x).df);
    }

    #[test]
    fn reproduces_a_cubic_free_even_function_closely() {
        // not-a-knot + symmetry reproduce even quadratics exactly
        let phi: Vec<f64> = [0.0, 0.1, 0.25, 0.3, 0.4].to_vec();
        let f: Vec<f64> = phi.iter().map(|p| 0.2 * p * p).collect();
        let s = SplineProfile::new(&phi, &f).unwrap();
        for x in [0.01, 0.07, 0.2, 0.33, 0.39] {
            let c = s.lift(x);
            assert!((c.f - 0.2 * x * x).abs() < 1e-14, "{x}");
            assert!((c.df - 0.4 * x).abs() < 1e-13);
            assert!((c.d2f - 0.4).abs() < 1e-12);
        }
    }

    #[test]
    fn c2_at_knots() {
        let (phi, f) = parabola_samples();
        let s = SplineProfile::new(&phi, &f).unwrap();
        for &k in &phi[1..phi.len() - 1] {
            let (l, r) = (s.lift(k - 1e-12), s.lift(k + 1e-12));
            assert!((l.df - r.df).abs() < 1e-9);
            assert!((l.d2f - r.d2f).abs() < 1e-9);
        }
    }
}
