//! Scalar root finders used by the preset solvers: a safeguarded (bracketed) Newton for
//! monotone functions and Brent's method for a bracketed sign change. Both allocate nothing.

use crate::error::{Result, VsaError};

/// Iteration budget of the root finders.
pub(crate) const MAX_ITER: u32 = 200;

/// Root of `r(x) = value(x) - target` on `[lo, hi]`, where `value` is non-decreasing and
/// `r(lo) <= 0 <= r(hi)`. `eval(x)` returns `(value, d value / dx)`. Newton steps are taken
/// from `x0` while they stay inside the current bracket; otherwise the bracket is bisected.
/// `r_tol` (>= 0) is the rounding level of `value`: `|r| <= r_tol` is accepted as a root
/// (needed where `value` is numerically flat, e.g. cancellation near a tiny target).
#[inline(always)]
pub(crate) fn bracketed_newton(
    eval: impl Fn(f64) -> (f64, f64),
    target: f64,
    r_tol: f64,
    mut lo: f64,
    mut hi: f64,
    x0: f64,
    what: &'static str,
) -> Result<f64> {
    let mut x = x0.clamp(lo, hi);
    let mut last_r = f64::INFINITY;
    let (mut best_x, mut best_r, mut stall) = (x, f64::INFINITY, 0u32);
    for _ in 0..MAX_ITER {
        let (v, dv) = eval(x);
        let r = v - target;
        if r == 0.0 || r.abs() <= r_tol {
            return Ok(x);
        }
        // Stagnation at the rounding noise of `value` (which may exceed eps |value| when
        // the element sums large terms of opposite sign): stop after 4 non-improving steps.
        if r.abs() < best_r {
            (best_x, best_r, stall) = (x, r.abs(), 0);
        } else {
            stall += 1;
            if stall >= 4 {
                return Ok(best_x);
            }
        }
        if !r.is_finite() {
            return Err(VsaError::NoConvergence {
                what,
                iterations: 0,
                residual: r,
            });
        }
        // Converged to the rounding level of the function itself, or to a residual that is
        // zero for any physical purpose (subnormal targets otherwise make the step test
        // oscillate at the subnormal spacing and never stop).
        // (a scale that overflows, e.g. dv x near f64::MAX, says nothing: keep iterating)
        let scale = target.abs() + v.abs() + (dv * x).abs();
        if (scale.is_finite() && r.abs() <= 4.0 * f64::EPSILON * scale) || r.abs() <= 1e-300 {
            return Ok(x);
        }
        if r < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        last_r = r;
        let newton = x - r / dv;
        let next = if dv > 0.0 && newton.is_finite() && newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 2.0 * f64::EPSILON * x.abs().max(f64::MIN_POSITIVE)
            || hi - lo <= 2.0 * f64::EPSILON * lo.abs().max(hi.abs())
        {
            // Converged to rounding: return the better of x and next.
            let (vn, _) = eval(next);
            return Ok(if (vn - target).abs() < r.abs() {
                next
            } else {
                x
            });
        }
        x = next;
    }
    Err(VsaError::NoConvergence {
        what,
        iterations: MAX_ITER,
        residual: last_r,
    })
}

/// Root of `g` on `[a, b]` with `g(a) = ga`, `g(b) = gb` of opposite signs (or one zero),
/// by Brent's method (inverse quadratic interpolation, secant, bisection), to an absolute
/// tolerance `xtol` on x.
pub(crate) fn brent(
    mut g: impl FnMut(f64) -> Result<f64>,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    xtol: f64,
    what: &'static str,
) -> Result<f64> {
    if fa == 0.0 {
        return Ok(a);
    }
    if fb == 0.0 {
        return Ok(b);
    }
    if fa.signum() == fb.signum() {
        return Err(VsaError::NoConvergence {
            what,
            iterations: 0,
            residual: fa.abs().min(fb.abs()),
        });
    }
    let mut c = a;
    let mut fc = fa;
    let mut d = b - a;
    let mut e = d;
    for _ in 0..MAX_ITER {
        if fb.signum() == fc.signum() {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 0.5 * xtol;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return Ok(b);
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol.copysign(m) };
        fb = g(b)?;
    }
    Err(VsaError::NoConvergence {
        what,
        iterations: MAX_ITER,
        residual: fb,
    })
}

/// Golden-section search for an extremum of `g` on `[a, b]` (`sign = 1` maximum,
/// `sign = -1` minimum). Returns `(x, g(x))`.
pub(crate) fn golden_extremum(
    mut g: impl FnMut(f64) -> Result<f64>,
    mut a: f64,
    mut b: f64,
    sign: f64,
) -> Result<(f64, f64)> {
    const R: f64 = 0.618_033_988_749_894_9;
    let mut x1 = b - R * (b - a);
    let mut x2 = a + R * (b - a);
    let mut f1 = sign * g(x1)?;
    let mut f2 = sign * g(x2)?;
    for _ in 0..MAX_ITER {
        if (b - a).abs() <= 4.0 * f64::EPSILON * a.abs().max(b.abs()).max(1e-300) {
            break;
        }
        if f1 > f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - R * (b - a);
            f1 = sign * g(x1)?;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + R * (b - a);
            f2 = sign * g(x2)?;
        }
    }
    Ok(if f1 > f2 {
        (x1, sign * f1)
    } else {
        (x2, sign * f2)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newton_finds_cubic_root() {
        let x =
            bracketed_newton(|x| (x * x * x, 3.0 * x * x), 8.0, 0.0, -5.0, 5.0, 0.0, "t").unwrap();
        assert!((x - 2.0).abs() < 1e-14);
    }

    #[test]
    fn brent_finds_cos_root() {
        let x = brent(
            |x| Ok(x.cos()),
            1.0,
            2.0,
            1f64.cos(),
            2f64.cos(),
            1e-15,
            "t",
        )
        .unwrap();
        assert!((x - core::f64::consts::FRAC_PI_2).abs() < 1e-14);
    }

    #[test]
    fn golden_finds_max() {
        let (x, v) = golden_extremum(|x| Ok(-(x - 0.3) * (x - 0.3) + 2.0), 0.0, 1.0, 1.0).unwrap();
        assert!((x - 0.3).abs() < 1e-7);
        assert!((v - 2.0).abs() < 1e-14);
    }
}
