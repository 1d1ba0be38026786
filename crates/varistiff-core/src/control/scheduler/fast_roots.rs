//! Roots of the closed-loop quartic in closed form (Ferrari: the resolvent cubic splits the
//! quartic into two real quadratics), polished by one Newton step per root (two when the first is large): a bounded number
//! of floating-point operations, no iteration that could run long. The bounded scheduler
//! uses it instead of the Schur iteration of [`super::super::poles::quartic_roots`]
//! (8,300 instructions per call) to evaluate the damping cost (14) many times per step.

use nalgebra::Complex;

type C = Complex<f64>;

/// Largest accepted Newton correction, relative to `|z| + 1` (scaled variable).
const MAX_STEP: f64 = 1e-2;
/// A first Newton correction larger than this, relative to `|z| + 1`, gets a second one.
const SECOND_STEP: f64 = 1e-7;

/// Largest real root of the monic cubic `m^3 + a m^2 + b m + c`, two Newton polishing
/// steps (kept only when they reduce the residual).
fn cubic_largest_root(a: f64, b: f64, c: f64) -> f64 {
    // depressed: m = x - a/3, x^3 + p x + q
    let a3 = a / 3.0;
    let p = b - a * a3;
    let q = 2.0 * a3 * a3 * a3 - a3 * b + c;
    let disc = 0.25 * q * q + p * p * p / 27.0;
    let x = if disc > 0.0 {
        // one real root (Cardano, the cancellation-free branch)
        let sq = disc.sqrt();
        let u = (-0.5 * q - q.signum() * sq).cbrt();
        if u != 0.0 {
            u - p / (3.0 * u)
        } else {
            0.0
        }
    } else if p < 0.0 {
        // three real roots; k = 0 is the largest
        let r = (-p / 3.0).sqrt();
        let arg = (-0.5 * q / (r * r * r)).clamp(-1.0, 1.0);
        2.0 * r * (arg.acos() / 3.0).cos()
    } else {
        0.0
    };
    let mut m = x - a3;
    let f = |m: f64| ((m + a) * m + b) * m + c;
    for _ in 0..2 {
        let fm = f(m);
        let d = (3.0 * m + 2.0 * a) * m + b;
        if d != 0.0 {
            let mn = m - fm / d;
            if mn.is_finite() && f(mn).abs() <= fm.abs() {
                m = mn;
            }
        }
    }
    m
}

/// Roots of `y^2 + beta y + gamma` (real coefficients), the real pair without cancellation.
fn quadratic(beta: f64, gamma: f64) -> [C; 2] {
    let disc = beta * beta - 4.0 * gamma;
    if disc >= 0.0 {
        let big = -0.5 * (beta + beta.signum() * disc.sqrt());
        let big = if big == 0.0 { -0.5 * beta } else { big };
        let small = if big != 0.0 { gamma / big } else { 0.0 };
        [C::new(big, 0.0), C::new(small, 0.0)]
    } else {
        let im = 0.5 * (-disc).sqrt();
        [C::new(-0.5 * beta, im), C::new(-0.5 * beta, -im)]
    }
}

/// One Newton step on `z^4 + a z^3 + b z^2 + c z + d` from `z` (squares the error of the
/// closed form), in real arithmetic for a real `z`. `z` is kept when the step is not finite
/// or not small against `|z| + 1`: near a multiple root `p'(z)` vanishes and the step is
/// rounding noise, while the closed form is already as accurate as the conditioning allows.
#[inline(always)]
fn newton(z: C, a: f64, b: f64, c: f64, d: f64) -> C {
    if z.im == 0.0 {
        let x = z.re;
        let f = (((x + a) * x + b) * x + c) * x + d;
        let df = ((4.0 * x + 3.0 * a) * x + 2.0 * b) * x + c;
        let step = f / df;
        return if step.is_finite() && step.abs() <= MAX_STEP * (x.abs() + 1.0) {
            C::new(x - step, 0.0)
        } else {
            z
        };
    }
    let f = (((z + a) * z + b) * z + c) * z + d;
    let df = ((z * 4.0 + 3.0 * a) * z + 2.0 * b) * z + c;
    let den = df.norm_sqr();
    if !(den > 0.0) {
        return z;
    }
    let step = f * df.conj() / den;
    let ok = step.re.is_finite() && step.im.is_finite();
    if ok && step.norm_sqr() <= MAX_STEP * MAX_STEP * (z.norm_sqr() + 1.0) {
        z - step
    } else {
        z
    }
}

/// Roots of the monic quartic `s^4 + c[3] s^3 + c[2] s^2 + c[1] s + c[0]`, computed on the
/// scaled variable `z = s / scale` as `quartic_roots` does. `None` for non-finite input or
/// output.
pub(crate) fn quartic_roots_fast(c: [f64; 4], scale: f64) -> Option<[C; 4]> {
    let (z, _) = scaled_roots(c, scale)?;
    Some(z.map(|z| C::new(z.re * scale, z.im * scale)))
}

/// The four damping ratios of the quartic's roots, ascending, as
/// `sorted_damping(&quartic_roots_fast(c, scale)?)` but from the scaled roots with a plain
/// square root (they are of order one, so `hypot`'s overflow guard is not needed; a
/// non-finite modulus falls back to it).
pub(crate) fn sorted_damping_fast(c: [f64; 4], scale: f64) -> Option<[f64; 4]> {
    let (z, _) = scaled_roots(c, scale)?;
    let mut xi = [0.0; 4];
    for (x, z) in xi.iter_mut().zip(z) {
        let m = (z.re * z.re + z.im * z.im).sqrt();
        *x = if m > 0.0 && m.is_finite() {
            -z.re / m
        } else {
            crate::control::poles::damping_ratio(z)
        };
    }
    crate::control::poles::sort4(&mut xi);
    Some(xi)
}

/// The sorted damping ratios (as [`sorted_damping_fast`]) and their derivatives with
/// respect to the coefficients `c` (`grad[i][k] = d xi_i / d c_k`), from the root
/// sensitivities `dz/db_k = -z^k / p'(z)` of the scaled quartic and
/// `dxi = (-y^2 dx + x y dy) / |z|^3` for `z = x + i y`. A root with a vanishing `p'(z)` (a
/// double root, where the damping is not differentiable) gets a zero gradient.
#[cfg(test)]
pub(crate) fn damping_gradient(c: [f64; 4], scale: f64) -> Option<([f64; 4], [[f64; 4]; 4])> {
    let (z, b) = scaled_roots(c, scale)?;
    Some(damping_gradient_from_roots(&z, &b, scale))
}

/// The sorted damping ratios of the scaled roots `z` (as [`damping_gradient`] computes
/// them, bit for bit), without the gradient: the value of a trial point.
pub(crate) fn damping_from_roots(z: &[C; 4]) -> [f64; 4] {
    let mut xi = [0.0; 4];
    for (x, z) in xi.iter_mut().zip(z) {
        let m = (z.re * z.re + z.im * z.im).sqrt();
        *x = if m > 0.0 && m.is_finite() {
            -z.re / m
        } else {
            crate::control::poles::damping_ratio(*z)
        };
    }
    insertion_sort(&mut xi, |x| *x);
    xi
}

/// [`damping_gradient`] from the scaled roots `z` and coefficients `b` of [`scaled_roots`].
pub(crate) fn damping_gradient_from_roots(
    z: &[C; 4],
    b: &[f64; 4],
    scale: f64,
) -> ([f64; 4], [[f64; 4]; 4]) {
    let z = *z;
    // d b_k / d c_k = scale^-(4 - k)
    let inv = 1.0 / scale;
    let db = [inv * inv * inv * inv, inv * inv * inv, inv * inv, inv];
    let mut items = [(0.0, [0.0; 4]); 4];
    for (item, z) in items.iter_mut().zip(z) {
        let m2 = z.re * z.re + z.im * z.im;
        let m = m2.sqrt();
        if !(m > 0.0 && m.is_finite()) {
            *item = (crate::control::poles::damping_ratio(z), [0.0; 4]);
            continue;
        }
        let xi = -z.re / m;
        let dp = ((z * 4.0 + 3.0 * b[3]) * z + 2.0 * b[2]) * z + b[1];
        let den = dp.norm_sqr();
        let mut g = [0.0; 4];
        if den > 1e-24 * (1.0 + m2 * m2 * m2) {
            let m3 = m2 * m;
            let (gx, gy) = (-z.im * z.im / m3, z.re * z.im / m3);
            let mut zk = C::new(1.0, 0.0);
            for k in 0..4 {
                // dz/db_k = -z^k / p'(z)
                let dz = -(zk * dp.conj()) / den;
                g[k] = (gx * dz.re + gy * dz.im) * db[k];
                zk *= z;
            }
        }
        *item = (xi, g);
    }
    insertion_sort(&mut items, |t| t.0);
    (items.map(|t| t.0), items.map(|t| t.1))
}

/// Ascending by `key`, stable (ties keep their order; the value and the gradient paths
/// sort alike).
#[inline(always)]
fn insertion_sort<T, K: Fn(&T) -> f64>(v: &mut [T; 4], key: K) {
    for i in 1..4 {
        let mut j = i;
        while j > 0 && key(&v[j - 1]) > key(&v[j]) {
            v.swap(j - 1, j);
            j -= 1;
        }
    }
}

/// The roots of the quartic in the scaled variable `z = s / scale`, and the scaled
/// coefficients `[b0, b1, b2, b3]`.
pub(crate) fn scaled_roots(c: [f64; 4], scale: f64) -> Option<([C; 4], [f64; 4])> {
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let s2 = scale * scale;
    let (a, b, cc, d) = (
        c[3] / scale,
        c[2] / s2,
        c[1] / (s2 * scale),
        c[0] / (s2 * s2),
    );
    if !(a.is_finite() && b.is_finite() && cc.is_finite() && d.is_finite()) {
        return None;
    }
    // depressed quartic y^4 + p y^2 + q y + r, z = y - a/4
    let a4 = 0.25 * a;
    let aa = a * a;
    let p = b - 0.375 * aa;
    let q = cc - 0.5 * a * b + 0.125 * aa * a;
    let r = d - 0.25 * a * cc + 0.0625 * aa * b - 3.0 / 256.0 * aa * aa;
    // resolvent: (y^2 + m)^2 = (2m - p) y^2 - q y + m^2 - r is a perfect square for the
    // largest root m of m^3 - p/2 m^2 - r m + (p r / 2 - q^2 / 8) (it is >= p/2)
    let m = cubic_largest_root(-0.5 * p, -r, 0.5 * p * r - 0.125 * q * q);
    let s2m = (2.0 * m - p).max(0.0);
    let sq = s2m.sqrt();
    let ys = if s2m > 1e-8 * (p.abs() + m.abs() + 1e-300) {
        // (y^2 + m - sq y + t)(y^2 + m + sq y - t), t = q / (2 sq)
        let t = q / (2.0 * sq);
        let u = quadratic(-sq, m + t);
        let v = quadratic(sq, m - t);
        [u[0], u[1], v[0], v[1]]
    } else {
        // q ~ 0: the biquadratic y^4 + p y^2 + r, y^2 = roots of w^2 + p w + r
        let w = quadratic(p, r);
        let (y0, y1) = (w[0].sqrt(), w[1].sqrt());
        [y0, -y0, y1, -y1]
    };
    let mut out = [C::new(0.0, 0.0); 4];
    for (o, y) in out.iter_mut().zip(ys) {
        let z0 = y - a4;
        let mut z = newton(z0, a, b, cc, d);
        // The closed form can lose digits to cancellation (a proptest case: damping off by
        // 4e-9 after one step). A large first correction means the start was far, so a
        // second step squares its error again; at most two steps keep the cost fixed.
        if (z - z0).norm_sqr() > SECOND_STEP * SECOND_STEP * (z.norm_sqr() + 1.0) {
            z = newton(z, a, b, cc, d);
        }
        if !(z.re.is_finite() && z.im.is_finite()) {
            return None;
        }
        *o = z;
    }
    Some((out, [d, cc, b, a]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::poles::{quartic_roots, sorted_damping};
    use proptest::prelude::*;

    fn from_pairs(xi: [f64; 2], w: [f64; 2]) -> [f64; 4] {
        crate::control::design::target_polynomial(xi, w)
    }

    fn coeffs(r: &[C; 4]) -> [f64; 4] {
        // monic prod (s - r_i): [c0, c1, c2, c3]
        let mut p = [
            C::new(1.0, 0.0),
            C::new(0.0, 0.0),
            C::new(0.0, 0.0),
            C::new(0.0, 0.0),
            C::new(0.0, 0.0),
        ];
        for (k, z) in r.iter().enumerate() {
            for j in (1..=k + 1).rev() {
                p[j] -= *z * p[j - 1];
            }
        }
        [p[4].re, p[3].re, p[2].re, p[1].re]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// Damping ratios agree with the Schur eigenvalues; the roots rebuild the polynomial.
        #[test]
        fn agrees_with_schur_and_rebuilds_the_polynomial(
            xi1 in 0.02f64..3.0, xi2 in 0.02f64..3.0,
            lw1 in -2.0f64..2.0, lw2 in -2.0f64..2.0, lscale in -3.0f64..3.0,
        ) {
            let s = 10f64.powf(lscale);
            let w = [s * 10f64.powf(lw1), s * 10f64.powf(lw2)];
            let c = from_pairs([xi1, xi2], w);
            let fast = quartic_roots_fast(c, s).unwrap();
            let schur = quartic_roots(c, s).unwrap();
            let dd = sorted_damping_fast(c, s).unwrap();
            let dr = sorted_damping(&fast);
            for i in 0..4 {
                prop_assert!((dd[i] - dr[i]).abs() < 1e-12, "{:?} vs {:?}", dd, dr);
            }
            let (df, ds) = (sorted_damping(&fast), sorted_damping(&schur));
            // near a double root both methods lose half the digits: compare loosely there
            let sep = (lw1 - lw2).abs() + (xi1 - xi2).abs() + (xi1 - 1.0).abs().min(0.05) + (xi2 - 1.0).abs().min(0.05);
            let tol = if sep > 0.05 { 1e-6 } else { 1e-3 };
            for i in 0..4 {
                prop_assert!((df[i] - ds[i]).abs() < tol, "{:?} vs {:?} for {:?}", df, ds, c);
            }
            let back = coeffs(&fast);
            let size = c.iter().zip([s.powi(4), s.powi(3), s * s, s]).map(|(v, k)| (v / k).abs()).fold(1.0, f64::max);
            for (k, sk) in [s.powi(4), s.powi(3), s * s, s].iter().enumerate() {
                prop_assert!(((back[k] - c[k]) / sk).abs() < 1e-7 * size, "{:?} vs {:?}", back, c);
            }
        }

        /// Any real quartic (also unstable, real roots, mixed): the roots rebuild it.
        #[test]
        fn random_real_quartics(r in proptest::array::uniform4(-10.0f64..10.0), im in 0.0f64..5.0) {
            let roots = [C::new(r[0], im), C::new(r[0], -im), C::new(r[1], 0.0), C::new(r[2] + 0.5 * r[3], 0.0)];
            let c = coeffs(&roots);
            let fast = quartic_roots_fast(c, 1.0).unwrap();
            let back = coeffs(&fast);
            let size = c.iter().fold(1.0f64, |m, v| m.max(v.abs()));
            for k in 0..4 {
                prop_assert!((back[k] - c[k]).abs() < 1e-7 * size, "{:?} vs {:?}", back, c);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(500))]

        /// The damping gradient against central differences of the damping ratios.
        #[test]
        fn damping_gradient_matches_finite_differences(
            xi1 in 0.05f64..0.95, xi2 in 0.05f64..0.95,
            lw1 in -1.0f64..1.0, dw in 0.2f64..1.0, lscale in -2.0f64..2.0,
        ) {
            // two pairs of equal damping swap places in the sorted damping under the
            // differences' step: the sorted damping has a kink there, no derivative
            prop_assume!((xi1 - xi2).abs() > 1e-3);
            let s = 10f64.powf(lscale);
            let c = from_pairs([xi1, xi2], [s * 10f64.powf(lw1), s * 10f64.powf(lw1 + dw)]);
            let (xi, g) = damping_gradient(c, s).unwrap();
            prop_assert_eq!(xi, sorted_damping_fast(c, s).unwrap());
            // the LM's split paths (value at every trial point, gradient at accepted ones)
            // give the same numbers, bit for bit
            let (z, b) = scaled_roots(c, s).unwrap();
            prop_assert_eq!(damping_from_roots(&z), xi);
            prop_assert_eq!(damping_gradient_from_roots(&z, &b, s), (xi, g));
            for k in 0..4 {
                let h = 1e-6 * c[k].abs();
                let (mut cp, mut cm) = (c, c);
                cp[k] += h;
                cm[k] -= h;
                let (xp, xm) = (sorted_damping_fast(cp, s).unwrap(), sorted_damping_fast(cm, s).unwrap());
                for i in 0..4 {
                    let fd = (xp[i] - xm[i]) / (2.0 * h);
                    let tol = 1e-5 * (fd.abs() + g[i][k].abs()) + 1e-9 / h.max(1e-300) * 1e-6;
                    prop_assert!((fd - g[i][k]).abs() <= tol, "i {} k {}: fd {} vs {}", i, k, fd, g[i][k]);
                }
            }
        }
    }

    #[test]
    fn double_pair_keeps_its_damping() {
        // a family member with both pairs equal: (z^2 + sqrt(2) z + 1)^2 in z = s / 0.609
        let c = [
            0.1377115783469595,
            0.6394002995599084,
            1.4843804275021117,
            1.723009244027502,
        ];
        let xi = sorted_damping_fast(c, 0.6091757602494767).unwrap();
        for x in xi {
            assert!(
                (x - core::f64::consts::FRAC_1_SQRT_2).abs() < 1e-6,
                "{xi:?}"
            );
        }
    }

    #[test]
    fn rejects_non_finite_input() {
        assert!(quartic_roots_fast([f64::NAN, 1.0, 1.0, 1.0], 1.0).is_none());
        assert!(quartic_roots_fast([1.0, 1.0, 1.0, 1.0], 0.0).is_none());
        assert!(quartic_roots_fast([1e300, 1.0, 1.0, 1.0], 1e-300).is_none());
    }
}
