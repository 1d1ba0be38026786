//! Closed-loop poles and damping ratios of the quartic characteristic polynomial, computed
//! allocation-free as the eigenvalues of a 4x4 companion matrix (real Schur form, fixed
//! iteration budget, so a failure is reported instead of looping).

use nalgebra::{Complex, Matrix4};

/// Damping ratio of one pole `lambda` (rad/s): `xi = -Re(lambda) / |lambda|`. A real stable
/// pole gives 1, a real unstable pole -1, an unstable complex pole a negative value; the
/// pole at the origin is defined as `xi = 1` (non-oscillatory).
#[inline]
pub fn damping_ratio(lambda: Complex<f64>) -> f64 {
    let m = lambda.norm();
    if m > 0.0 && m.is_finite() {
        -lambda.re / m
    } else if m == 0.0 {
        1.0
    } else {
        -1.0
    }
}

/// Roots of the monic quartic `s^4 + c[3] s^3 + c[2] s^2 + c[1] s + c[0]`, computed on the
/// scaled variable `z = s / scale` (`scale` > 0, rad/s) for conditioning. `None` when a
/// coefficient is non-finite or the Schur iteration fails within its budget.
pub fn quartic_roots(c: [f64; 4], scale: f64) -> Option<[Complex<f64>; 4]> {
    if !(scale > 0.0 && scale.is_finite()) {
        return None;
    }
    let s2 = scale * scale;
    let b3 = c[3] / scale;
    let b2 = c[2] / s2;
    let b1 = c[1] / (s2 * scale);
    let b0 = c[0] / (s2 * s2);
    if !(b3.is_finite() && b2.is_finite() && b1.is_finite() && b0.is_finite()) {
        return None;
    }
    let m = Matrix4::new(
        -b3, -b2, -b1, -b0, //
        1.0, 0.0, 0.0, 0.0, //
        0.0, 1.0, 0.0, 0.0, //
        0.0, 0.0, 1.0, 0.0,
    );
    let schur = nalgebra::linalg::Schur::try_new(m, f64::EPSILON, 400)?;
    let ev = schur.complex_eigenvalues();
    let mut out = [Complex::new(0.0, 0.0); 4];
    for (o, e) in out.iter_mut().zip(ev.iter()) {
        if !(e.re.is_finite() && e.im.is_finite()) {
            return None;
        }
        *o = Complex::new(e.re * scale, e.im * scale);
    }
    Some(out)
}

/// The two roots of `s^2 + 2 xi w s + w^2` (`xi` >= 0, `w` > 0 rad/s), in closed form:
/// `-xi w +- j w sqrt(1 - xi^2)` for `xi < 1`, the real pair `-w (xi +- sqrt(xi^2 - 1))`
/// for `xi >= 1` (the larger one computed directly, the smaller one as `w^2 / larger`, so
/// that neither loses digits to cancellation). A target pair of the pole placement
/// ([`super::design::target_polynomial`]); no root finding involved.
#[inline]
pub fn pair_roots(xi: f64, w: f64) -> [Complex<f64>; 2] {
    if xi < 1.0 {
        let re = -xi * w;
        let im = w * ((1.0 - xi) * (1.0 + xi)).sqrt();
        [Complex::new(re, im), Complex::new(re, -im)]
    } else {
        let big = -w * (xi + ((xi - 1.0) * (xi + 1.0)).sqrt());
        [Complex::new(big, 0.0), Complex::new(w * w / big, 0.0)]
    }
}

/// Damping ratios of four poles, sorted ascending.
pub fn sorted_damping(poles: &[Complex<f64>; 4]) -> [f64; 4] {
    let mut xi = [0.0; 4];
    for (x, p) in xi.iter_mut().zip(poles.iter()) {
        *x = damping_ratio(*p);
    }
    sort4(&mut xi);
    xi
}

/// Sorts four numbers ascending (insertion sort, no allocation; NaN-free input).
pub(crate) fn sort4(v: &mut [f64; 4]) {
    for i in 1..4 {
        let mut j = i;
        while j > 0 && v[j - 1] > v[j] {
            v.swap(j - 1, j);
            j -= 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly_from_pairs(xi: [f64; 2], w: [f64; 2]) -> [f64; 4] {
        // (s^2 + 2 xi1 w1 s + w1^2)(s^2 + 2 xi2 w2 s + w2^2)
        let (a1, a0) = (2.0 * xi[0] * w[0], w[0] * w[0]);
        let (b1, b0) = (2.0 * xi[1] * w[1], w[1] * w[1]);
        [a0 * b0, a1 * b0 + a0 * b1, a0 + b0 + a1 * b1, a1 + b1]
    }

    #[test]
    fn recovers_damping_and_frequency_of_known_pairs() {
        for &(xi, w, scale) in &[
            ([0.3, 0.9], [2.0, 7.0], 3.0),
            ([0.707, 0.5], [100.0, 300.0], 1.0),
            ([0.1, 0.2], [1e-2, 5e-2], 1e-2),
        ] {
            let roots = quartic_roots(poly_from_pairs(xi, w), scale).unwrap();
            let d = sorted_damping(&roots);
            let mut want = [xi[0], xi[0], xi[1], xi[1]];
            sort4(&mut want);
            for i in 0..4 {
                assert!((d[i] - want[i]).abs() < 1e-8, "{d:?} vs {want:?}");
            }
            let mut prod = 1.0;
            for r in roots.iter() {
                prod *= r.norm();
            }
            let want_prod = w[0] * w[0] * w[1] * w[1];
            assert!((prod / want_prod - 1.0).abs() < 1e-8);
        }
    }

    #[test]
    fn pair_roots_are_the_roots_of_the_pair_polynomial() {
        for &(xi, w) in &[
            (0.0, 3.0),
            (0.3, 2.0),
            (0.707, 100.0),
            (0.999_999, 1e-2),
            (1.0, 5.0),
            (1.000_001, 5.0),
            (3.0, 7.0),
            (10.0, 1e3),
        ] {
            let r = pair_roots(xi, w);
            for z in r {
                // residual of s^2 + 2 xi w s + w^2, relative to the size of its terms
                let v = z * z + z * (2.0 * xi * w) + w * w;
                let size = z.norm_sqr() + 2.0 * xi * w * z.norm() + w * w;
                assert!(v.norm() <= 1e-14 * size, "xi {xi} w {w}: {z} -> {v}");
            }
            // Vieta: sum -2 xi w, product w^2
            let (s, p) = (r[0] + r[1], r[0] * r[1]);
            assert!((s.re + 2.0 * xi * w).abs() <= 1e-14 * (2.0 * xi * w).max(w));
            assert!(s.im.abs() <= 1e-14 * w);
            assert!((p.re - w * w).abs() <= 1e-14 * w * w && p.im.abs() <= 1e-14 * w * w);
            let d = damping_ratio(r[0]);
            assert!((d - xi.min(1.0)).abs() < 1e-14, "xi {xi}: damping {d}");
        }
    }

    #[test]
    fn real_and_unstable_poles() {
        // (s+1)(s+2)(s-3)(s+4)
        let c = [-24.0, -10.0, 5.0, 4.0];
        // expand: (s^2+3s+2)(s^2+s-12) = s^4 + 4s^3 + (-12+3+2)s^2 + (-36+2)s - 24
        let c = [c[0], -34.0, -7.0, 4.0];
        let d = sorted_damping(&quartic_roots(c, 1.0).unwrap());
        assert!((d[0] + 1.0).abs() < 1e-9);
        for x in &d[1..] {
            assert!((x - 1.0).abs() < 1e-9);
        }
        assert_eq!(damping_ratio(Complex::new(0.0, 0.0)), 1.0);
        assert!(quartic_roots([f64::NAN, 0.0, 0.0, 0.0], 1.0).is_none());
        assert!(quartic_roots([1.0, 0.0, 0.0, 0.0], 0.0).is_none());
    }
}
