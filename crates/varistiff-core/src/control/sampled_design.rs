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
        let (psi, gamma) =
            undamped_exponential(&a, b2, t).unwrap_or_else(|| pade_exponential(&a, b2, t));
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
        // a conjugate pair maps to a conjugate pair (delta_root(conj s) = conj
        // delta_root(s): cos is even, sin odd): one evaluation per pair
        let root = |s: Complex<f64>| delta_root(s / self.w_ref, t);
        let roots = if s[1] == s[0].conj() && s[3] == s[2].conj() {
            let (a, b) = (root(s[0]), root(s[2]));
            [a, a.conj(), b, b.conj()]
        } else {
            s.map(root)
        };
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

/// 2 x 2 matrices (row-major) for [`undamped_exponential`].
type M2 = [[f64; 2]; 2];

#[inline(always)]
fn mul2(a: &M2, b: &M2) -> M2 {
    [
        [
            a[0][0] * b[0][0] + a[0][1] * b[1][0],
            a[0][0] * b[0][1] + a[0][1] * b[1][1],
        ],
        [
            a[1][0] * b[0][0] + a[1][1] * b[1][0],
            a[1][0] * b[0][1] + a[1][1] * b[1][1],
        ],
    ]
}

/// `c I + y m`, the step of a Horner scheme in the 2 x 2 matrix y.
#[inline(always)]
fn horner2(y: &M2, m: &M2, c: f64) -> M2 {
    let p = mul2(y, m);
    [[p[0][0] + c, p[0][1]], [p[1][0], p[1][1] + c]]
}

/// Largest scaled `|K| t^2` (infinity norm) of the undamped exponential: 4^8 / 4, i.e.
/// at most eight doublings; beyond it (periods of many plant oscillations) nalgebra's
/// general exponential.
const UNDAMPED_MAX: f64 = 16384.0;

/// (Psi, Gamma) of the period `t` (s) by nalgebra's 5 x 5 Pade exponential of the scaled
/// `[[A t, b t], [0, 0]]`, b = (0, `b2`, 0, 0): Psi = (e^(A t) - I) / t, Gamma = the
/// integral of e^(A s) b over the period / t. The path of damped joints (and the tests'
/// reference for the undamped closed form).
pub(super) fn pade_exponential(a: &Matrix4<f64>, b2: f64, t: f64) -> (Matrix4<f64>, Vector4<f64>) {
    let mut aug = Matrix5::<f64>::zeros();
    aug.fixed_view_mut::<4, 4>(0, 0).copy_from(&(a * t));
    aug[(1, 4)] = b2 * t;
    let e = aug.exp();
    let mut psi = e.fixed_view::<4, 4>(0, 0).into_owned();
    for i in 0..4 {
        psi[(i, i)] -= 1.0;
    }
    (psi / t, e.fixed_view::<4, 1>(0, 4).into_owned() / t)
}

/// `(Psi, gamma) = ((exp(A t) - I) / t, int_0^t exp(A s) ds b / t)` of the scaled joint
/// matrix `a` without damping (rows 0 and 2 the rate identities, no rate terms in rows 1
/// and 3) and the input `b = b2 e_1`, in closed form, or None when `a` has damping (or
/// `t` is not finite and positive, or the norm exceeds [`UNDAMPED_MAX`]).
///
/// Undamped, the joint is `x'' = -K x` in x = (theta, q) (v = x' = (theta', q')), so with
/// the commuting matrix functions of K, C(s) = cos(sqrt(K) s) and S(s) = sin(sqrt(K) s) /
/// sqrt(K) (entire in K: `C = sum (-K s^2)^i / (2i)!`, `S = s sum (-K s^2)^i / (2i+1)!`):
///
/// ```text
/// exp(A s) = [[C, S], [-K S, C]],  int_0^t exp(A s) ds (0, b) = (W b, S(t) b),
/// W = int_0^t S = K^-1 (I - C(t)) = 2 S(t/2)^2.
/// ```
///
/// Evaluated at h = t / 2^j with `|K| h^2 <= 1/4` by the two series to their 8th terms
/// (truncation below 1e-17 relatively), E = C - I kept apart from I (no cancellation in
/// Psi), then doubled j times: `E(2h) = 2 E (E + 2 I)`, `S(2h) = 2 S (I + E)`. The 2 x 2
/// algebra is ~40 times cheaper than the 5 x 5 Pade exponential it replaces here and agrees
/// with it to rounding (`tests.rs`).
fn undamped_exponential(a: &Matrix4<f64>, b2: f64, t: f64) -> Option<(Matrix4<f64>, Vector4<f64>)> {
    let undamped = a[(1, 1)] == 0.0 && a[(1, 3)] == 0.0 && a[(3, 1)] == 0.0 && a[(3, 3)] == 0.0;
    if !(undamped && t > 0.0 && t.is_finite()) {
        return None;
    }
    // K: x'' = -K x
    let k: M2 = [[-a[(1, 0)], -a[(1, 2)]], [-a[(3, 0)], -a[(3, 2)]]];
    let norm = (k[0][0].abs() + k[0][1].abs()).max(k[1][0].abs() + k[1][1].abs()) * t * t;
    if !(norm <= UNDAMPED_MAX) {
        return None;
    }
    let mut j = 1u32;
    let mut scaled = norm / 4.0;
    while scaled > 0.25 {
        scaled /= 4.0;
        j += 1;
    }
    let h = t / f64::from(1u32 << j);
    let h2 = h * h;
    let y: M2 = [
        [-k[0][0] * h2, -k[0][1] * h2],
        [-k[1][0] * h2, -k[1][1] * h2],
    ];
    // 1 / (2i)! and 1 / (2i + 1)!, i = 0..=8
    const EVEN: [f64; 9] = [
        1.0,
        1.0 / 2.0,
        1.0 / 24.0,
        1.0 / 720.0,
        1.0 / 40_320.0,
        1.0 / 3_628_800.0,
        1.0 / 479_001_600.0,
        1.0 / 87_178_291_200.0,
        1.0 / 20_922_789_888_000.0,
    ];
    const ODD: [f64; 9] = [
        1.0,
        1.0 / 6.0,
        1.0 / 120.0,
        1.0 / 5_040.0,
        1.0 / 362_880.0,
        1.0 / 39_916_800.0,
        1.0 / 6_227_020_800.0,
        1.0 / 1_307_674_368_000.0,
        1.0 / 355_687_428_096_000.0,
    ];
    // E = y (1/2! + y (1/4! + ... + y / 16!)), S / h = 1 + y (1/3! + ... + y / 17!)
    let mut e: M2 = [[EVEN[8], 0.0], [0.0, EVEN[8]]];
    let mut s: M2 = [[ODD[8], 0.0], [0.0, ODD[8]]];
    for i in (1..8).rev() {
        e = horner2(&y, &e, EVEN[i]);
        s = horner2(&y, &s, ODD[i]);
    }
    let e0 = mul2(&y, &e);
    let s0 = horner2(&y, &s, ODD[0]);
    let (mut e, mut s) = (
        e0,
        [[s0[0][0] * h, s0[0][1] * h], [s0[1][0] * h, s0[1][1] * h]],
    );
    let mut w: M2 = [[0.0; 2]; 2];
    for r in 0..j {
        if r + 1 == j {
            // W(t) = 2 S(t/2)^2
            let s2 = mul2(&s, &s);
            w = [
                [2.0 * s2[0][0], 2.0 * s2[0][1]],
                [2.0 * s2[1][0], 2.0 * s2[1][1]],
            ];
        }
        let e_plus_2 = [[e[0][0] + 2.0, e[0][1]], [e[1][0], e[1][1] + 2.0]];
        let e_plus_1 = [[e[0][0] + 1.0, e[0][1]], [e[1][0], e[1][1] + 1.0]];
        let ee = mul2(&e, &e_plus_2);
        let ss = mul2(&s, &e_plus_1);
        e = [
            [2.0 * ee[0][0], 2.0 * ee[0][1]],
            [2.0 * ee[1][0], 2.0 * ee[1][1]],
        ];
        s = [
            [2.0 * ss[0][0], 2.0 * ss[0][1]],
            [2.0 * ss[1][0], 2.0 * ss[1][1]],
        ];
    }
    let ks = mul2(&k, &s);
    // state order (theta, theta', q, q'): x_a at 2a, v_a at 2a + 1
    let mut psi = Matrix4::<f64>::zeros();
    for ra in 0..2 {
        for cb in 0..2 {
            psi[(2 * ra, 2 * cb)] = e[ra][cb] / t;
            psi[(2 * ra, 2 * cb + 1)] = s[ra][cb] / t;
            psi[(2 * ra + 1, 2 * cb)] = -ks[ra][cb] / t;
            psi[(2 * ra + 1, 2 * cb + 1)] = e[ra][cb] / t;
        }
    }
    let gamma = Vector4::new(
        w[0][0] * b2 / t,
        s[0][0] * b2 / t,
        w[1][0] * b2 / t,
        s[1][0] * b2 / t,
    );
    Some((psi, gamma))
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
