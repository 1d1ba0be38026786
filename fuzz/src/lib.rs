//! Shared decoding of raw fuzzer bytes into varistiff inputs, and the invariant checks.
//! Every target panics (= a crash libFuzzer reports) exactly when an invariant fails:
//! a panic inside the core, or an `Ok` output that is non-finite / out of its bounds.

use varistiff_core::catalog;
use varistiff_core::elastic::ElasticEval;
use varistiff_core::spec::{
    BavsSpec, CamProfileSpec, CamRollerSpec, ElementSpec, LinearSpec, QuasiAntagonisticSpec,
    SinhAntagonisticSpec,
};
use varistiff_core::{ElasticElement, Joint};

/// Reads bytes as a stream of values; missing bytes read as zeros.
pub struct Bytes<'a> {
    data: &'a [u8],
}

impl<'a> Bytes<'a> {
    pub fn new(data: &'a [u8]) -> Self {
        Self { data }
    }
    pub fn u8(&mut self) -> u8 {
        match self.data.split_first() {
            Some((b, rest)) => {
                self.data = rest;
                *b
            }
            None => 0,
        }
    }
    /// An f64: the first byte selects an edge value (NaN, +-inf, 0, extremes), a value in
    /// a sensible range, or the raw bits of the next 8 bytes.
    pub fn f64(&mut self) -> f64 {
        let tag = self.u8();
        let mut raw = [0u8; 8];
        for b in raw.iter_mut() {
            *b = self.u8();
        }
        let bits = u64::from_le_bytes(raw);
        let unit = (bits >> 11) as f64 / (1u64 << 53) as f64; // [0, 1)
        match tag % 16 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 0.0,
            4 => f64::MAX,
            5 => f64::MIN_POSITIVE,
            6 => 5e-324,
            7 => -f64::MAX,
            8 | 9 => 4.0 * unit - 2.0,
            10 | 11 => 1e3 * unit,
            12 => 2e4 * unit - 1e4,
            _ => f64::from_bits(bits),
        }
    }
    pub fn f64s<const N: usize>(&mut self) -> [f64; N] {
        let mut out = [0.0; N];
        for v in out.iter_mut() {
            *v = self.f64();
        }
        out
    }
    /// A number in [0, 1].
    pub fn unit(&mut self) -> f64 {
        self.u8() as f64 / 255.0
    }
}

/// `a + u (b - a)` for `u` in [0, 1], written so that it cannot overflow for finite `a <= b`
/// (`b - a` alone overflows for ranges wider than f64::MAX) and clamped into `[a, b]`.
pub fn lerp(a: f64, b: f64, u: f64) -> f64 {
    ((1.0 - u) * a + u * b).clamp(a, b)
}

/// An element from arbitrary parameters, built through its [`ElementSpec`] (`None` when
/// the spec is rejected). The slots of `p` per kind are fixed, so a corpus input keeps its
/// meaning.
pub fn build_element(kind: u8, p: [f64; 6]) -> Option<ElasticElement> {
    element_spec(kind, p).build().ok()
}

/// The spec of [`build_element`]: kind `kind % 6` (a cam-roller twice, with a circular and
/// a polynomial profile) and its parameters from the slots of `p`.
pub fn element_spec(kind: u8, p: [f64; 6]) -> ElementSpec {
    let cam = |profile| {
        ElementSpec::CamRoller(CamRollerSpec {
            k: p[0],
            sigma_min: p[1],
            sigma_max: p[2],
            phi_max: p[3],
            profile,
        })
    };
    match kind % 6 {
        0 => ElementSpec::Linear(LinearSpec {
            k: p[0],
            phi_max: p[1],
        }),
        1 => ElementSpec::QuasiAntagonistic(QuasiAntagonisticSpec {
            a: p[0],
            b: p[1],
            sigma_min: p[2],
            sigma_max: p[3],
            phi_max: p[4],
        }),
        2 => ElementSpec::SinhAntagonistic(SinhAntagonisticSpec {
            k: p[0],
            a: p[1],
            sigma_max: p[2],
            deflection_limit: p[3],
        }),
        3 => ElementSpec::Bavs(BavsSpec {
            ka: p[0],
            kb: p[1],
            ke: p[2],
            sigma_max: p[3],
            deflection_limit: p[4],
        }),
        4 => cam(CamProfileSpec::CircularGroove {
            rho: p[5],
            radius: p[4],
        }),
        _ => cam(CamProfileSpec::Polynomial {
            coeffs: [p[5], p[4].abs(), 0.0, 0.0],
        }),
    }
}

/// A built-in joint by index (wraps).
pub fn catalog_joint(i: u8) -> Joint {
    let names = catalog::JOINT_NAMES;
    let name = names[i as usize % names.len()];
    match catalog::by_name(name) {
        Some(Ok(j)) => j,
        _ => panic!("catalog joint {name} failed to build"),
    }
}

/// Every field of an evaluation is finite.
pub fn eval_finite(e: &ElasticEval) -> bool {
    [
        e.potential,
        e.tau,
        e.k_phi,
        e.dk_dphi,
        e.dtau_dsigma,
        e.dv_dsigma,
        e.j_r,
        e.dj_r_dphi,
    ]
    .iter()
    .all(|v| v.is_finite())
}
