//! The preset inverses on a built-in or an arbitrary element with arbitrary torque,
//! stiffness and preset: Ok outputs finite, in range, round-tripping.
#![no_main]
use libfuzzer_sys::fuzz_target;
use varistiff_core::{preset, ElasticElement, VsaError};
use varistiff_fuzz::{build_element, catalog_joint, lerp, Bytes};

fn check(el: &ElasticElement, tau: f64, k: f64, sigma: f64) {
    let (lo, hi) = el.sigma_range();
    if let Ok(phi) = preset::deflection_for_torque(el, tau, sigma) {
        assert!(
            phi.is_finite() && phi.abs() <= el.phi_max(sigma),
            "phi {phi}"
        );
        let (t_lo, t_hi) = preset::torque_range_at_sigma(el, sigma).expect("sigma was accepted");
        let back = el.eval(phi, sigma).tau;
        assert!(
            (back - tau).abs() <= 1e-6 * (1.0 + t_lo.abs().max(t_hi.abs())),
            "{el:?}: tau {tau} back {back}"
        );
    }
    match preset::stiffness_range_at_torque(el, tau) {
        Ok((kmin, kmax)) => assert!(
            kmin.is_finite() && kmax.is_finite() && 0.0 < kmin && kmin <= kmax,
            "{el:?}: range ({kmin}, {kmax}) at {tau}"
        ),
        Err(e) => assert!(
            matches!(
                e,
                VsaError::NonFinite { .. } | VsaError::InfeasibleTorque { .. }
            ),
            "{el:?} at tau {tau}: {e}"
        ),
    }
    if let Ok(p) = preset::solve_preset(el, tau, k) {
        assert!(
            p.sigma.is_finite() && p.sigma >= lo && p.sigma <= hi,
            "{p:?}"
        );
        assert!(
            p.phi.is_finite() && p.phi.abs() <= el.phi_max(p.sigma),
            "{p:?}"
        );
    }
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes::new(data);
    let sel = b.u8();
    let el = if sel % 2 == 0 {
        catalog_joint(sel / 2).element().clone()
    } else {
        let kind = b.u8();
        match build_element(kind, b.f64s::<6>()) {
            Some(e) => e,
            None => return,
        }
    };
    let [tau, k, sigma] = b.f64s::<3>();
    check(&el, tau, k, sigma);
    // In-range preset, torque inside the limits at that preset.
    let (lo, hi) = el.sigma_range();
    let s = lerp(lo, hi, b.unit());
    let (t_lo, t_hi) = preset::torque_range_at_sigma(&el, s).expect("in-range sigma");
    let t = lerp(t_lo, t_hi, b.unit());
    assert!(
        preset::deflection_for_torque(&el, t, s).is_ok(),
        "{el:?} {t} {s}"
    );
    check(&el, t, k, s);
});
