//! Feasible stiffness at a given torque (paper Figs. 8 and 11): over the adjuster range and
//! within the deflection limit, which stiffness k_phi can be realised while the spring
//! carries the torque tau?
//!
//! QA-Joint: closed form. From (19)-(20), k_phi^2 - b^2 tau^2 = (2ab e^{-b sigma})^2, so at a
//! fixed torque k_phi(sigma) = sqrt(b^2 tau^2 + (2ab e^{-b sigma})^2) decreases with sigma;
//! the deflection limit bounds sigma by tau <= 2a e^{-b sigma} sinh(b phi_max). Hence also
//! k_phi > b |tau| always.
//!
//! Other elements: a scan of the sigma range (grid of [`N_GRID`] intervals), with the
//! boundaries of the feasible set (where |phi| reaches phi_max) located by bisection and
//! interior extrema of k_phi(sigma) refined by golden section, so that k_phi need not be
//! monotone in sigma. The scan allocates nothing.

use super::deflection::{deflection_unchecked, torque_feasible, torque_limits_unchecked, EDGE_TOL};
use super::roots::golden_extremum;
use crate::elastic::ElasticElement;
use crate::error::{finite, Result, VsaError};

/// Grid intervals of the sigma scan.
pub(crate) const N_GRID: usize = 64;
const CAP: usize = 4 * N_GRID + 8;

/// One point of the scan: a feasible sigma, the stiffness there and the index of the
/// connected feasible segment it belongs to.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Node {
    pub sigma: f64,
    pub k: f64,
    pub seg: u32,
}

/// Feasible nodes at one torque, sorted by sigma.
pub(crate) struct Scan {
    nodes: [Node; CAP],
    len: usize,
}

impl Scan {
    pub(crate) fn nodes(&self) -> &[Node] {
        &self.nodes[..self.len.min(CAP)]
    }
    fn push(&mut self, n: Node) {
        if let Some(slot) = self.nodes.get_mut(self.len) {
            *slot = n;
            self.len += 1;
        }
    }
    pub(crate) fn k_range(&self) -> (f64, f64) {
        self.nodes()
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), n| {
                (lo.min(n.k), hi.max(n.k))
            })
    }
}

/// Stiffness k_phi at preset sigma while carrying torque tau. Used only at sigma values the
/// scan has classified as feasible: a torque beyond the limit there (by rounding, at a
/// feasibility boundary) is taken at the deflection limit instead of failing.
#[inline]
pub(crate) fn stiffness_at(element: &ElasticElement, tau: f64, sigma: f64) -> Result<f64> {
    let m = element.phi_max(sigma);
    let (t_lo, t_hi) = torque_limits_unchecked(element, sigma);
    let phi = if tau >= t_hi {
        m
    } else if tau <= t_lo {
        -m
    } else {
        deflection_unchecked(element, tau, sigma)?
    };
    Ok(element.eval(phi, sigma).k_phi)
}

/// The overall torque interval (N m) of the element: the extremes of the limits
/// [`super::torque_range_at_sigma`] over the scan grid of the sigma range (exact for
/// elements whose torque limit is monotone in sigma, as all built-in ones are).
pub fn torque_limits(element: &ElasticElement) -> (f64, f64) {
    let (lo, hi) = element.sigma_range();
    let mut out = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..=N_GRID {
        let s = grid(lo, hi, i);
        let (a, b) = torque_limits_unchecked(element, s);
        out = (out.0.min(a), out.1.max(b));
    }
    out
}

#[inline]
fn grid(lo: f64, hi: f64, i: usize) -> f64 {
    if i >= N_GRID {
        hi
    } else {
        lo + (hi - lo) * (i as f64 / N_GRID as f64)
    }
}

/// Scans the sigma range at torque `tau` (finite).
pub(crate) fn scan(element: &ElasticElement, tau: f64) -> Result<Scan> {
    let (lo, hi) = element.sigma_range();
    let mut sc = Scan {
        nodes: [Node::default(); CAP],
        len: 0,
    };
    if lo == hi {
        if torque_feasible(element, tau, lo) {
            let k = stiffness_at(element, tau, lo)?;
            sc.push(Node {
                sigma: lo,
                k,
                seg: 0,
            });
        }
        return Ok(sc);
    }
    let mut seg = 0u32;
    let mut prev: Option<(f64, bool)> = None;
    for i in 0..=N_GRID {
        let s = grid(lo, hi, i);
        let feas = torque_feasible(element, tau, s);
        if let Some((sp, fp)) = prev {
            if fp != feas {
                // boundary between sp and s: bisect the feasibility predicate
                let (mut a, mut b) = if fp { (sp, s) } else { (s, sp) }; // a feasible
                for _ in 0..200 {
                    let mid = 0.5 * (a + b);
                    if mid == a || mid == b {
                        break;
                    }
                    if torque_feasible(element, tau, mid) {
                        a = mid;
                    } else {
                        b = mid;
                    }
                }
                let k = stiffness_at(element, tau, a)?;
                if !fp {
                    seg += 1;
                }
                sc.push(Node { sigma: a, k, seg });
            }
        }
        if feas {
            let k = stiffness_at(element, tau, s)?;
            sc.push(Node { sigma: s, k, seg });
        }
        prev = Some((s, feas));
    }
    // Interior extrema of k(sigma) inside a segment: refine by golden section.
    let base = sc.len;
    for i in 1..base.saturating_sub(1) {
        let (l, c, r) = (sc.nodes[i - 1], sc.nodes[i], sc.nodes[i + 1]);
        if l.seg != c.seg || c.seg != r.seg {
            continue;
        }
        let sign = if c.k > l.k && c.k > r.k {
            1.0
        } else if c.k < l.k && c.k < r.k {
            -1.0
        } else {
            continue;
        };
        let (x, k) = golden_extremum(|s| stiffness_at(element, tau, s), l.sigma, r.sigma, sign)?;
        sc.push(Node {
            sigma: x,
            k,
            seg: c.seg,
        });
    }
    // An extremum between the first (last) two nodes of a segment is invisible to the
    // triple test above: search the end intervals too, for a minimum if the end node is the
    // lower one, else for a maximum, and keep it if it beats both nodes.
    for i in 0..base.saturating_sub(1) {
        let (l, r) = (sc.nodes[i], sc.nodes[i + 1]);
        if l.seg != r.seg {
            continue;
        }
        let first = i == 0 || sc.nodes[i - 1].seg != l.seg;
        let last = i + 2 >= base || sc.nodes[i + 2].seg != r.seg;
        if !(first || last) {
            continue;
        }
        let end_k = if first { l.k } else { r.k };
        let other_k = if first { r.k } else { l.k };
        let sign = if end_k < other_k { -1.0 } else { 1.0 };
        let (x, k) = golden_extremum(|s| stiffness_at(element, tau, s), l.sigma, r.sigma, sign)?;
        if sign * (k - l.k) > 0.0 && sign * (k - r.k) > 0.0 {
            sc.push(Node {
                sigma: x,
                k,
                seg: l.seg,
            });
        }
    }
    let len = sc.len.min(CAP);
    sc.nodes[..len].sort_unstable_by(|a, b| a.sigma.total_cmp(&b.sigma));
    Ok(sc)
}

/// The feasible stiffness interval `(k_min, k_max)` (N m/rad) at torque `tau` (N m): over
/// presets sigma in the adjuster range whose deflection for `tau` stays within
/// phi_max(sigma). QA-Joint: closed form (see the module doc; k > b |tau|). Linear: `(k, k)`.
///
/// Errors: non-finite `tau` (`NonFinite` naming "tau"); a torque no preset can carry
/// ([`VsaError::InfeasibleTorque`] with the element's overall torque interval).
pub fn stiffness_range_at_torque(element: &ElasticElement, tau: f64) -> Result<(f64, f64)> {
    finite("tau", tau)?;
    if let ElasticElement::QuasiAntagonistic(e) = element {
        let (a, b) = (e.a(), e.b());
        let (lo, hi) = element.sigma_range();
        let s_top = qa_sigma_limit(element, tau, lo, hi)?;
        let k_of = |s: f64| {
            let z = 2.0 * a * b * (-b * s).exp();
            // hypot: no underflow/overflow of the squares for extreme a, b.
            (b * tau).hypot(z)
        };
        return Ok((k_of(s_top), k_of(lo)));
    }
    let sc = scan(element, tau)?;
    if sc.len == 0 {
        let (t_lo, t_hi) = torque_limits(element);
        return Err(VsaError::InfeasibleTorque {
            torque: tau,
            tau_min: t_lo,
            tau_max: t_hi,
        });
    }
    Ok(sc.k_range())
}

/// QA-Joint: the largest feasible sigma at torque tau, min(hi, (1/b) ln(2a sinh(b phi_max)/|tau|)),
/// or `InfeasibleTorque` when even sigma = lo cannot carry tau.
pub(crate) fn qa_sigma_limit(element: &ElasticElement, tau: f64, lo: f64, hi: f64) -> Result<f64> {
    let ElasticElement::QuasiAntagonistic(e) = element else {
        return Ok(hi);
    };
    let (a, b) = (e.a(), e.b());
    if tau == 0.0 {
        return Ok(hi);
    }
    let s_lim = (2.0 * a * (b * e.phi_max()).sinh() / tau.abs()).ln() / b;
    if s_lim < lo - EDGE_TOL * (hi - lo) {
        let (t_lo, t_hi) = torque_limits_unchecked(element, lo);
        return Err(VsaError::InfeasibleTorque {
            torque: tau,
            tau_min: t_lo,
            tau_max: t_hi,
        });
    }
    Ok(s_lim.clamp(lo, hi))
}
