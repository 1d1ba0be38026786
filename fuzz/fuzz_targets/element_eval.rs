//! Element constructors and `checked_eval` on arbitrary parameters and points.
#![no_main]
use libfuzzer_sys::fuzz_target;
use varistiff_fuzz::{build_element, eval_finite, lerp, Bytes};

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes::new(data);
    let kind = b.u8();
    let p = b.f64s::<6>();
    let Some(el) = build_element(kind, p) else {
        return;
    };
    let (phi, sigma) = (b.f64(), b.f64());
    if let Ok(e) = el.checked_eval(phi, sigma) {
        assert!(eval_finite(&e), "{el:?} at ({phi}, {sigma}): {e:?}");
    }
    let (lo, hi) = el.sigma_range();
    let s = lerp(lo, hi, b.unit());
    let ph = (2.0 * b.unit() - 1.0) * el.phi_max(s);
    let e = el
        .checked_eval(ph, s)
        .unwrap_or_else(|e| panic!("{el:?} rejects an in-range point ({ph}, {s}): {e}"));
    assert!(
        eval_finite(&e) && e.k_phi > 0.0,
        "{el:?} at ({ph}, {s}): {e:?}"
    );
});
