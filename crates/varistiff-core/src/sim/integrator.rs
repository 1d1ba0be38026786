//! Fixed-step integrators of the augmented state
//! `y = [theta, q, sigma, dtheta, dq, dsigma, E_diss, W_in]`; the last two integrate the
//! dissipated power and the input power alongside the state, so that
//! E_kin + E_pot + E_diss - W_in is conserved up to the integrator's own error.

use crate::error::Result;

/// Size of the augmented state.
pub(crate) const N: usize = 8;

/// One RK4 step of size `h` from time `t`; `f(t, y)` is the right-hand side.
#[cfg(test)]
#[inline]
pub(crate) fn rk4<F>(f: &mut F, t: f64, h: f64, y: &mut [f64; N]) -> Result<()>
where
    F: FnMut(f64, &[f64; N]) -> Result<[f64; N]>,
{
    rk4_into(&mut into(f), t, h, y)
}

/// One semi-implicit Euler step ([`semi_implicit_euler_into`]) with a right-hand side
/// `f(t, y)` that returns the derivative.
#[cfg(test)]
#[inline]
pub(crate) fn semi_implicit_euler<F>(
    f: &mut F,
    t: f64,
    h: f64,
    y: &mut [f64; N],
    sigma_dynamic: bool,
) -> Result<()>
where
    F: FnMut(f64, &[f64; N]) -> Result<[f64; N]>,
{
    semi_implicit_euler_into(&mut into(f), t, h, y, sigma_dynamic)
}

/// Adapts a right-hand side that returns the derivative to one that writes it.
#[cfg(test)]
fn into<F>(f: &mut F) -> impl FnMut(f64, &[f64; N], &mut [f64; N]) -> Result<()> + '_
where
    F: FnMut(f64, &[f64; N]) -> Result<[f64; N]>,
{
    move |t, y, out| {
        *out = f(t, y)?;
        Ok(())
    }
}

/// One RK4 step of size `h` from time `t`; `f(t, y, out)` writes the right-hand side at
/// `(t, y)` into `out` (no large value returned through a `Result` on the hot path).
#[inline]
pub(crate) fn rk4_into<F>(f: &mut F, t: f64, h: f64, y: &mut [f64; N]) -> Result<()>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]) -> Result<()>,
{
    let (mut k1, mut k2, mut k3, mut k4) = ([0.0; N], [0.0; N], [0.0; N], [0.0; N]);
    f(t, y, &mut k1)?;
    let mut tmp = [0.0; N];
    for i in 0..N {
        tmp[i] = y[i] + 0.5 * h * k1[i];
    }
    f(t + 0.5 * h, &tmp, &mut k2)?;
    for i in 0..N {
        tmp[i] = y[i] + 0.5 * h * k2[i];
    }
    f(t + 0.5 * h, &tmp, &mut k3)?;
    for i in 0..N {
        tmp[i] = y[i] + h * k3[i];
    }
    f(t + h, &tmp, &mut k4)?;
    for i in 0..N {
        y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    Ok(())
}

/// One semi-implicit (symplectic) Euler step: velocities (and the power integrals) with
/// the derivative at the start of the step, then theta, q with the new velocities; sigma
/// with its new velocity when it is dynamic, else with its kinematic rate. `f(t, y, out)`
/// writes the right-hand side into `out`.
///
/// E_diss and W_in (slots 6, 7) are thus booked by the left-endpoint rule, h times the
/// power at the start of the step: E_diss never decreases, and the balance
/// E_kin + E_pot + E_diss - W_in holds to O(h) (first order, no secular drift; see
/// docs/dynamics.md section 8). Use RK4 where the balance must be tight.
#[inline]
pub(crate) fn semi_implicit_euler_into<F>(
    f: &mut F,
    t: f64,
    h: f64,
    y: &mut [f64; N],
    sigma_dynamic: bool,
) -> Result<()>
where
    F: FnMut(f64, &[f64; N], &mut [f64; N]) -> Result<()>,
{
    let mut d = [0.0; N];
    f(t, y, &mut d)?;
    for i in 3..N {
        y[i] += h * d[i];
    }
    y[0] += h * y[3];
    y[1] += h * y[4];
    y[2] += h * if sigma_dynamic { y[5] } else { d[2] };
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator x'' = -x in slots 0 and 3.
    fn osc(_t: f64, y: &[f64; N]) -> Result<[f64; N]> {
        let mut d = [0.0; N];
        d[0] = y[3];
        d[3] = -y[0];
        Ok(d)
    }

    #[test]
    fn rk4_is_fourth_order() {
        let err = |h: f64| {
            let mut y = [0.0; N];
            y[0] = 1.0;
            let n = (1.0 / h).round() as usize;
            for k in 0..n {
                rk4(&mut osc, k as f64 * h, h, &mut y).unwrap();
            }
            (y[0] - 1.0f64.cos()).abs()
        };
        let ratio = err(0.02) / err(0.01);
        assert!(ratio > 14.0 && ratio < 18.0, "ratio {ratio}");
    }

    #[test]
    fn semi_implicit_euler_keeps_oscillator_energy_bounded() {
        let mut y = [0.0; N];
        y[0] = 1.0;
        let h = 0.01;
        let mut max_dev: f64 = 0.0;
        for k in 0..100_000 {
            semi_implicit_euler(&mut osc, k as f64 * h, h, &mut y, true).unwrap();
            let e = 0.5 * (y[0] * y[0] + y[3] * y[3]);
            max_dev = max_dev.max((e - 0.5).abs());
        }
        // bounded O(h) oscillation, no secular growth over 1000 s
        assert!(max_dev < 0.01, "{max_dev}");
    }
}
