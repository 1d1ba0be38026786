//! A small box-constrained Levenberg-Marquardt least-squares solver on at most four
//! variables: fixed iteration budget, forward-difference Jacobian, projection onto the box,
//! steps accepted only when the cost decreases (so the result is never worse than the
//! projected start). Allocation-free (stack arrays, nalgebra fixed-size matrices).

use nalgebra::{Matrix4, Vector4};

/// Result of [`minimise`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct LmResult {
    pub x: [f64; 4],
}

/// Result of [`minimise_budget`]: the point, its cost (`f64::MAX` when not finite) and
/// the number of residual evaluations spent.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LmOutcome {
    pub x: [f64; 4],
    pub cost: f64,
    pub evals: u32,
}

#[inline]
fn cost_of(r: &[f64; 4]) -> f64 {
    let c = r.iter().map(|v| v * v).sum::<f64>();
    if c.is_finite() {
        c
    } else {
        f64::MAX
    }
}

#[inline]
fn project(x: &mut [f64; 4], lo: &[f64; 4], hi: &[f64; 4]) {
    for i in 0..4 {
        if !x[i].is_finite() {
            x[i] = 0.0;
        }
        x[i] = x[i].clamp(lo[i], hi[i]);
    }
}

/// The variables free to move: those not on a bound with the descent direction pointing
/// outwards (shared by both Levenberg-Marquardt loops).
#[inline]
fn free_variables(
    x: &[f64; 4],
    grad: &Vector4<f64>,
    lo: &[f64; 4],
    hi: &[f64; 4],
    n: usize,
) -> [bool; 4] {
    let mut free = [false; 4];
    for j in 0..n {
        let at_lo = x[j] <= lo[j] && grad[j] > 0.0;
        let at_hi = x[j] >= hi[j] && grad[j] < 0.0;
        free[j] = !(at_lo || at_hi);
    }
    free
}

/// The projected Levenberg-Marquardt trial point for damping `mu` on the free variables,
/// or `None` when the damped normal equations have no finite solution.
#[inline]
#[allow(clippy::too_many_arguments)]
fn trial_point(
    x: &[f64; 4],
    jtj: &Matrix4<f64>,
    grad: &Vector4<f64>,
    free: &[bool; 4],
    mu: f64,
    n: usize,
    lo: &[f64; 4],
    hi: &[f64; 4],
) -> Option<[f64; 4]> {
    trial_point_with(x, jtj, grad, free, mu, n, lo, hi, |m, rhs| {
        m.lu().solve(rhs)
    })
}

/// [`trial_point`] with the damped normal equations solved by `solve`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn trial_point_with<S: Fn(&Matrix4<f64>, &Vector4<f64>) -> Option<Vector4<f64>>>(
    x: &[f64; 4],
    jtj: &Matrix4<f64>,
    grad: &Vector4<f64>,
    free: &[bool; 4],
    mu: f64,
    n: usize,
    lo: &[f64; 4],
    hi: &[f64; 4],
    solve: S,
) -> Option<[f64; 4]> {
    let mut m = Matrix4::<f64>::identity();
    let mut rhs = Vector4::<f64>::zeros();
    for a in 0..4 {
        if !free[a] {
            continue;
        }
        rhs[a] = -grad[a];
        for b in 0..4 {
            if free[b] {
                m[(a, b)] = jtj[(a, b)];
            }
        }
        m[(a, a)] = jtj[(a, a)] * (1.0 + mu) + mu * 1e-6;
    }
    let step = match solve(&m, &rhs) {
        Some(s) if s.iter().all(|v| v.is_finite()) => s,
        _ => return None,
    };
    let mut xn = *x;
    for j in 0..n {
        if free[j] {
            xn[j] += step[j];
        }
    }
    project(&mut xn, lo, hi);
    Some(xn)
}

/// Minimises `|residual(x)|^2` over the box `[lo, hi]` in the first `n` variables (the
/// others stay at `x0`). `residual` must return finite values or the cost is `f64::MAX`.
pub(crate) fn minimise<F>(
    residual: F,
    x0: [f64; 4],
    lo: [f64; 4],
    hi: [f64; 4],
    n: usize,
    max_iter: u32,
) -> LmResult
where
    F: Fn(&[f64; 4]) -> [f64; 4],
{
    // u32::MAX evaluations never bind: the arithmetic is that of the iteration budget alone
    LmResult {
        x: minimise_budget(residual, x0, lo, hi, n, max_iter, u32::MAX).x,
    }
}

/// [`minimise`] with a hard budget of `max_evals` (>= 1) residual evaluations in all: an
/// iteration starts only while its Jacobian and one trial step fit into the budget, and
/// the trial steps stop when it is spent. The result is the best point found (steps are
/// accepted only when they decrease the cost), inside the box.
pub(crate) fn minimise_budget<F>(
    residual: F,
    x0: [f64; 4],
    lo: [f64; 4],
    hi: [f64; 4],
    n: usize,
    max_iter: u32,
    max_evals: u32,
) -> LmOutcome
where
    F: Fn(&[f64; 4]) -> [f64; 4],
{
    let n = n.min(4);
    let mut x = x0;
    project(&mut x, &lo, &hi);
    let mut r = residual(&x);
    let mut evals = 1u32;
    let mut cost = cost_of(&r);
    let mut mu = 1e-2;
    for _ in 0..max_iter {
        if cost == 0.0 || cost == f64::MAX {
            break;
        }
        if evals.saturating_add(n as u32 + 1) > max_evals {
            break;
        }
        evals += n as u32;
        // Forward-difference Jacobian, one column per free variable.
        let mut jac = Matrix4::<f64>::zeros();
        let mut grad = Vector4::<f64>::zeros();
        for j in 0..n {
            let h = 1e-6 * x[j].abs().max(1.0);
            let mut xp = x;
            // Step inwards when at the upper bound.
            let hs = if xp[j] + h > hi[j] { -h } else { h };
            xp[j] += hs;
            let rp = residual(&xp);
            for i in 0..4 {
                jac[(i, j)] = (rp[i] - r[i]) / hs;
            }
        }
        for j in 0..n {
            grad[j] = (0..4).map(|i| jac[(i, j)] * r[i]).sum();
        }
        let free = free_variables(&x, &grad, &lo, &hi, n);
        let jtj = jac.transpose() * jac;
        let mut improved = false;
        for _ in 0..8 {
            let Some(xn) = trial_point(&x, &jtj, &grad, &free, mu, n, &lo, &hi) else {
                mu *= 10.0;
                continue;
            };
            if evals >= max_evals {
                break;
            }
            evals += 1;
            let rn = residual(&xn);
            let cn = cost_of(&rn);
            if cn < cost {
                x = xn;
                r = rn;
                cost = cn;
                mu = (mu / 3.0).max(1e-12);
                improved = true;
                break;
            }
            mu *= 4.0;
        }
        if !improved {
            break;
        }
    }
    LmOutcome { x, cost, evals }
}

/// Solves `m s = rhs` for the damped normal matrix `m` (symmetric positive definite unless
/// rounding broke it) by nalgebra's Cholesky factorisation (static 4 x 4: no allocation), a
/// quarter of the LU's work; falls back to the LU when the factorisation fails.
fn solve_spd(m: &Matrix4<f64>, rhs: &Vector4<f64>) -> Option<Vector4<f64>> {
    match m.cholesky() {
        Some(c) => Some(c.solve(rhs)),
        None => m.lu().solve(rhs),
    }
}

/// Relative cost decrease below which the budgeted LM with Jacobian stops.
const STALL_REL: f64 = 1e-3;

/// [`minimise_budget`] for a residual with an analytic Jacobian: `f(x) = (r, s)` is one
/// evaluation (counted), `jac(x, &s)` its Jacobian `J[(i, j)] = dr_i/dx_j` (non-finite
/// entries read as 0) from what `f` left in `s` (e.g. the roots), computed only at accepted
/// points where the iteration continues (rejected trial points need no Jacobian). One
/// evaluation per trial point instead of `n + 1`, the same projected, monotone LM
/// otherwise, except that it stops once an accepted step lowers the cost by less than
/// [`STALL_REL`] of it (at a constrained optimum the monotone LM otherwise spends the whole
/// budget on improvements in the last digits).
#[allow(clippy::too_many_arguments)]
pub(crate) fn minimise_budget_jac<F, J, S>(
    f: F,
    jac_of: J,
    x0: [f64; 4],
    lo: [f64; 4],
    hi: [f64; 4],
    n: usize,
    max_iter: u32,
    max_evals: u32,
) -> LmOutcome
where
    F: Fn(&[f64; 4]) -> ([f64; 4], S),
    J: Fn(&[f64; 4], &S) -> Matrix4<f64>,
{
    let n = n.min(4);
    let mut x = x0;
    project(&mut x, &lo, &hi);
    let (mut r, mut s) = f(&x);
    let mut evals = 1u32;
    let mut cost = cost_of(&r);
    let mut mu = 1e-2;
    for _ in 0..max_iter {
        if cost == 0.0 || cost == f64::MAX || evals >= max_evals {
            break;
        }
        let mut jac = jac_of(&x, &s);
        for v in jac.iter_mut() {
            if !v.is_finite() {
                *v = 0.0;
            }
        }
        for j in n..4 {
            for i in 0..4 {
                jac[(i, j)] = 0.0;
            }
        }
        let mut grad = Vector4::<f64>::zeros();
        for j in 0..n {
            grad[j] = (0..4).map(|i| jac[(i, j)] * r[i]).sum();
        }
        let free = free_variables(&x, &grad, &lo, &hi, n);
        let jtj = jac.transpose() * jac;
        let mut improved = false;
        let mut stalled = false;
        for _ in 0..8 {
            let Some(xn) = trial_point_with(&x, &jtj, &grad, &free, mu, n, &lo, &hi, solve_spd)
            else {
                mu *= 10.0;
                continue;
            };
            if evals >= max_evals {
                break;
            }
            evals += 1;
            let (rn, sn) = f(&xn);
            let cn = cost_of(&rn);
            if cn < cost {
                stalled = cost - cn <= STALL_REL * cost;
                x = xn;
                r = rn;
                s = sn;
                cost = cn;
                mu = (mu / 3.0).max(1e-12);
                improved = true;
                break;
            }
            mu *= 4.0;
        }
        if !improved || stalled {
            break;
        }
    }
    LmOutcome { x, cost, evals }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_bounded_rosenbrock_like_problem() {
        // residuals (10 (x1 - x0^2), 1 - x0), optimum (1, 1); box forces x0 <= 0.5.
        let f = |x: &[f64; 4]| [10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0], 0.0, 0.0];
        let lo = [-2.0, -2.0, 0.0, 0.0];
        let hi = [0.5, 2.0, 0.0, 0.0];
        let start = [-1.5, 1.5, 0.0, 0.0];
        let r = minimise(f, start, lo, hi, 2, 200);
        assert!((r.x[0] - 0.5).abs() < 1e-6, "{:?}", r.x);
        assert!((r.x[1] - 0.25).abs() < 1e-4, "{:?}", r.x);
        let c0 = cost_of(&f(&start));
        assert!(cost_of(&f(&r.x)) <= c0);
    }

    #[test]
    fn cholesky_solve_agrees_with_the_lu_and_falls_back_on_indefinite_matrices() {
        let a = Matrix4::new(
            2.0, 0.3, -1.0, 0.5, 0.1, 1.5, 0.2, -0.7, 0.0, 0.4, 3.0, 0.1, 1.2, -0.3, 0.2, 0.9,
        );
        let spd = a.transpose() * a + Matrix4::identity() * 1e-3;
        let rhs = Vector4::new(1.0, -2.0, 0.5, 3.0);
        let (c, l) = (
            solve_spd(&spd, &rhs).unwrap(),
            spd.lu().solve(&rhs).unwrap(),
        );
        assert!((c - l).norm() <= 1e-10 * l.norm(), "{c} vs {l}");
        assert!((spd * c - rhs).norm() <= 1e-10 * rhs.norm());
        // indefinite: the LU's answer, bit for bit
        let ind = Matrix4::from_diagonal(&Vector4::new(1.0, -2.0, 3.0, 4.0));
        assert_eq!(solve_spd(&ind, &rhs), ind.lu().solve(&rhs));
    }

    #[test]
    fn budget_counts_every_evaluation_and_keeps_the_best_point() {
        use core::cell::Cell;
        let f = |x: &[f64; 4]| [10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0], 0.0, 0.0];
        let lo = [-2.0, -2.0, 0.0, 0.0];
        let hi = [0.5, 2.0, 0.0, 0.0];
        let start = [-1.5, 1.5, 0.0, 0.0];
        let full = minimise(f, start, lo, hi, 2, 200);
        for budget in [1u32, 2, 3, 4, 7, 20, 50, 100_000] {
            let calls = Cell::new(0u32);
            let g = |x: &[f64; 4]| {
                calls.set(calls.get() + 1);
                f(x)
            };
            let out = minimise_budget(g, start, lo, hi, 2, 200, budget);
            assert_eq!(out.evals, calls.get());
            assert!(out.evals <= budget, "{} > {budget}", out.evals);
            assert_eq!(out.cost, cost_of(&f(&out.x)));
            assert!(out.cost <= cost_of(&f(&start)));
            for i in 0..2 {
                assert!(out.x[i] >= lo[i] && out.x[i] <= hi[i]);
            }
        }
        // with its analytic Jacobian: the same optimum, the budget respected
        let fj = |x: &[f64; 4], _: &()| {
            let mut j = Matrix4::zeros();
            j[(0, 0)] = -20.0 * x[0];
            j[(0, 1)] = 10.0;
            j[(1, 0)] = -1.0;
            j
        };
        for budget in [1u32, 3, 10, 200] {
            let calls = Cell::new(0u32);
            let g = |x: &[f64; 4]| {
                calls.set(calls.get() + 1);
                (f(x), ())
            };
            let out = minimise_budget_jac(g, fj, start, lo, hi, 2, 200, budget);
            assert_eq!(out.evals, calls.get());
            assert!(out.evals <= budget && out.cost <= cost_of(&f(&start)));
            if budget == 200 {
                assert!((out.x[0] - 0.5).abs() < 1e-6 && (out.x[1] - 0.25).abs() < 1e-4);
            }
        }
        // an unbinding budget is the iteration-only solver, bit for bit
        let big = minimise_budget(f, start, lo, hi, 2, 200, u32::MAX);
        assert_eq!(big.x, full.x);
    }
}
