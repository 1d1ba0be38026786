//! The sampling-aware closed-form design: gains of controller (12) that place the poles of
//! the *sampled* loop where the paper's design (14) puts the continuous ones.
//!
//! A controller running every control period T holds its motor torque in between
//! (zero-order hold). Over one period the linearised joint (8)-(9) maps
//! `x_{k+1} = (Phi - Gamma k') x_k` with `Phi = exp(A T)`, `Gamma = int_0^T exp(A s) ds b`
//! and the state feedback `u = -k' x` of (12) in the state (theta, thetadot, q, qdot):
//!
//! ```text
//! k = (kp + kt k_phi, kd + ks k_phi, -kt k_phi, -ks k_phi)
//! ```
//!
//! (the module doc of [`super::design`]), one-to-one with the four gains. The paper's
//! design places the continuous poles `s_i`; here the sampled eigenvalues are placed at
//! `z_i = exp(s_i T)`, the values those poles would give if the loop were continuous. For
//! a short period both designs agree; when `|s| T` nears one radian (a light link on a
//! stiff spring at 1 kHz) the continuous design loses its damping, or its stability, in
//! the sampled loop while this one keeps it by construction.
//!
//! **Computation.** By the matrix determinant lemma the characteristic polynomial of
//! `Phi - Gamma k'` is affine in k. It is written in the delta operator `w = (z - 1) / T`
//! (`Psi = (Phi - I) / T`, `gamma = Gamma / T`), whose roots tend to the continuous poles,
//! so that nothing degenerates for a short period: with `adj(w I - Psi) = sum_i w^i B_i`
//! (Faddeev-LeVerrier) the closed-loop coefficients are `c_i + (B_i gamma) . k`, and the
//! gains solve one 4x4 linear system. Time is scaled by the link's reference frequency
//! `w_ref` and the rates by `w_ref` (balanced entries, well-conditioned exponential).
//! Allocation-free: fixed-size matrices only.

use nalgebra::{Complex, Matrix4, Matrix5, Vector4};

use super::design::PoleTargets;
use super::linear_plant::LinearPlant;
use super::poles::{pair_roots, quartic_roots};
use crate::controller::Gains;
use crate::error::{positive, Result, VsaError};

/// Largest 1-norm of the scaled `A T` accepted: beyond it the period spans many
/// oscillations of the plant, and the design (and its exponential) is meaningless.
const MAX_SCALED_NORM: f64 = 1e4;

/// The joint (8)-(9) sampled with its motor torque held over the control period, in the
/// delta form of the module doc. Immutable; built per scheduling step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledPlant {
    /// Reference frequency `w_ref` (rad/s): the time and rate scale.
    w_ref: f64,
    /// Control period T (s).
    period: f64,
    /// k_phi (N m/rad), to map the state feedback to the gains of (12).
    k_phi: f64,
    /// Monic open-loop delta polynomial `[c0, c1, c2, c3]` (scaled: `w / w_ref`).
    open: [f64; 4],
    /// Row i: `(B_i gamma)'` in the scaled state, so that the closed-loop coefficients are
    /// `open + rows k_scaled`.
    rows: Matrix4<f64>,
}

/// State scales: `x = S x_scaled` with S = diag(1, w_ref, 1, w_ref) (angles, rates).
#[inline]
fn state_scales(w: f64) -> [f64; 4] {
    [1.0, w, 1.0, w]
}

impl SampledPlant {
    /// `plant` sampled at the control period `control_dt` (s, > 0). Errors: a period so
    /// long against the plant's dynamics that `|A| T` exceeds 10^4 in scaled units
    /// (`OutOfRange` on `control_dt`), or a non-finite exponential.
    pub fn new(plant: &LinearPlant, control_dt: f64) -> Result<Self> {
        positive("control_dt", control_dt)?;
        let (jt, jq, k, gm, d) = plant.parts();
        let w = plant.reference_frequency();
        let t = w * control_dt;
        let w2 = w * w;
        // A scaled: S^-1 A S / w_ref, and b scaled: S^-1 b / w_ref.
        let a = Matrix4::new(
            0.0,
            1.0,
            0.0,
            0.0, //
            -k / (jt * w2),
            -d / (jt * w),
            k / (jt * w2),
            d / (jt * w), //
            0.0,
            0.0,
            0.0,
            1.0, //
            k / (jq * w2),
            d / (jq * w),
            -(k + gm) / (jq * w2),
            -d / (jq * w),
        );
        let b2 = 1.0 / (jt * w2);
        let norm = (0..4)
            .map(|j| (0..4).map(|i| a[(i, j)].abs()).sum::<f64>())
            .fold(b2.abs(), f64::max)
            * t;
        if !(norm <= MAX_SCALED_NORM) {
            return Err(VsaError::OutOfRange {
                name: "control_dt",
                value: control_dt,
                min: 0.0,
                max: control_dt * MAX_SCALED_NORM / norm,
            });
        }
        let mut aug = Matrix5::<f64>::zeros();
        aug.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * t));
        aug[(1, 4)] = b2 * t;
        let e = aug.exp();
        let mut psi = e.fixed_view::<4, 4>(0, 0).into_owned();
        for i in 0..4 {
            psi[(i, i)] -= 1.0;
        }
        let psi = psi / t;
        let gamma: Vector4<f64> = e.fixed_view::<4, 1>(0, 4).into_owned() / t;
        // Faddeev-LeVerrier: B_3 = I, B_{i-1} = Psi B_i + c_i I, c_{i-1} = -tr(Psi B_{i-1}) / (4 - i + 1).
        let mut open = [0.0; 4];
        let mut rows = Matrix4::<f64>::zeros();
        let mut bi = Matrix4::<f64>::identity();
        for (step, i) in (0..4).rev().enumerate() {
            let pb = psi * bi;
            open[i] = -pb.trace() / (step + 1) as f64;
            rows.set_row(i, &(bi * gamma).transpose());
            bi = pb + Matrix4::identity() * open[i];
        }
        let finite = open.iter().all(|c| c.is_finite()) && rows.iter().all(|r| r.is_finite());
        if !finite {
            return Err(VsaError::NonFinite {
                name: "sampled plant",
                value: open.iter().sum(),
            });
        }
        Ok(Self {
            w_ref: w,
            period: control_dt,
            k_phi: k,
            open,
            rows,
        })
    }

    /// The control period T (s).
    pub fn control_dt(&self) -> f64 {
        self.period
    }

    /// The scaled state feedback `S k` of gains `g`.
    fn feedback(&self, g: &Gains) -> Vector4<f64> {
        let k = self.k_phi;
        let s = state_scales(self.w_ref);
        Vector4::new(
            (g.kp + g.kt * k) * s[0],
            (g.kd + g.ks * k) * s[1],
            -g.kt * k * s[2],
            -g.ks * k * s[3],
        )
    }

    /// Monic closed-loop delta polynomial (scaled) under gains `g`.
    fn closed_loop(&self, g: &Gains) -> [f64; 4] {
        let c = self.rows * self.feedback(g);
        [
            self.open[0] + c[0],
            self.open[1] + c[1],
            self.open[2] + c[2],
            self.open[3] + c[3],
        ]
    }

    /// The eigenvalues z of the one-period map under gains `g`, or None when they cannot
    /// be computed (non-finite gains).
    pub fn eigenvalues(&self, g: &Gains) -> Option<[Complex<f64>; 4]> {
        let t = self.w_ref * self.period;
        let w = quartic_roots(self.closed_loop(g), 1.0)?;
        Some(w.map(|w| Complex::new(1.0, 0.0) + w * t))
    }

    /// The continuous poles the sampled eigenvalues stand for, `s = ln(z) / T` (rad/s),
    /// computed from the delta roots without cancellation; None as [`Self::eigenvalues`].
    /// An eigenvalue z = 0 (deadbeat) maps to a real pole at `-inf`, reported as
    /// `-1e300` rad/s.
    pub fn poles(&self, g: &Gains) -> Option<[Complex<f64>; 4]> {
        let t = self.w_ref * self.period;
        let w = quartic_roots(self.closed_loop(g), 1.0)?;
        Some(w.map(|w| {
            let x = w * t;
            let log_abs = 0.5 * (2.0 * x.re + x.norm_sqr()).ln_1p();
            let arg = x.im.atan2(1.0 + x.re);
            let s = Complex::new(log_abs, arg) * (self.w_ref / t);
            if s.re.is_finite() {
                s
            } else {
                Complex::new(-1e300, 0.0)
            }
        }))
    }

    /// The gains whose sampled loop has the eigenvalues `exp(s_i T)` for the four
    /// continuous poles `s` (rad/s; complex ones in conjugate pairs). Errors: the sampled
    /// plant is not controllable (a period at a multiple of the half period of a plant
    /// mode) or the gains are not finite.
    pub fn gains_for_poles(&self, s: [Complex<f64>; 4]) -> Result<Gains> {
        let t = self.w_ref * self.period;
        // Monic polynomial of the four scaled delta roots (exp(s T) - 1) / T.
        let roots = s.map(|s| delta_root(s / self.w_ref, t));
        let target = monic_from_roots(&roots);
        let rhs = Vector4::new(
            target[0] - self.open[0],
            target[1] - self.open[1],
            target[2] - self.open[2],
            target[3] - self.open[3],
        );
        let ks = self.rows.lu().solve(&rhs).ok_or(VsaError::Invalid {
            name: "control_dt",
            value: self.period,
            valid: "the sampled joint is not controllable at this period (a multiple of half a plant period)",
        })?;
        let sc = state_scales(self.w_ref);
        let k = [ks[0] / sc[0], ks[1] / sc[1], ks[2] / sc[2], ks[3] / sc[3]];
        let kt = -k[2] / self.k_phi;
        let ks = -k[3] / self.k_phi;
        let g = Gains {
            kp: k[0] - kt * self.k_phi,
            kd: k[1] - ks * self.k_phi,
            kt,
            ks,
        };
        if [g.kp, g.kd, g.kt, g.ks].iter().all(|v| v.is_finite()) {
            Ok(g)
        } else {
            Err(VsaError::NonFinite {
                name: "gains",
                value: g.kp + g.kd + g.kt + g.ks,
            })
        }
    }
}

/// `(exp(s t) - 1) / t` for a scaled pole s and scaled period t, without cancellation.
fn delta_root(s: Complex<f64>, t: f64) -> Complex<f64> {
    let (a, b) = (s.re * t, s.im * t);
    let half = (0.5 * b).sin();
    let re = a.exp_m1() * b.cos() - 2.0 * half * half;
    let im = a.exp() * b.sin();
    Complex::new(re, im) / t
}

/// Coefficients `[c0, c1, c2, c3]` of the monic quartic with `roots` (conjugate pairs
/// give real coefficients; the imaginary rounding is dropped).
fn monic_from_roots(roots: &[Complex<f64>; 4]) -> [f64; 4] {
    let one = Complex::new(1.0, 0.0);
    let zero = Complex::new(0.0, 0.0);
    // Coefficients low to high, leading 1 implicit at the end.
    let mut c = [one, zero, zero, zero, zero];
    for (n, r) in roots.iter().enumerate() {
        // multiply by (w - r): degree n -> n + 1
        for i in (0..=n + 1).rev() {
            let lower = if i > 0 { c[i - 1] } else { zero };
            let here = if i <= n { c[i] } else { zero };
            c[i] = lower - here * r;
        }
    }
    [c[0].re, c[1].re, c[2].re, c[3].re]
}

/// The sampling-aware closed-form design: the paper's pole targets (both pairs at
/// `ratio * w_ref`, damping `xi`) placed as sampled eigenvalues `exp(s T)` of the loop
/// run at `control_dt` (s, > 0). Tends to [`super::design::design_gains`] as
/// `control_dt -> 0`.
pub fn sampled_design_gains(
    plant: &LinearPlant,
    targets: &PoleTargets,
    control_dt: f64,
) -> Result<Gains> {
    let sampled = SampledPlant::new(plant, control_dt)?;
    sampled.gains_for_poles(target_poles(plant, targets))
}

/// The four continuous target poles of `targets` on `plant` (rad/s).
pub fn target_poles(plant: &LinearPlant, targets: &PoleTargets) -> [Complex<f64>; 4] {
    let w = plant.reference_frequency();
    let (xi, r) = (targets.xi(), targets.ratio());
    let (a, b) = (pair_roots(xi[0], r[0] * w), pair_roots(xi[1], r[1] * w));
    [a[0], a[1], b[0], b[1]]
}

#[cfg(test)]
mod tests;
