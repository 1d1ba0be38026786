//! Modal decomposition of a robot's linearised link dynamics, allocation-free, for the
//! modal gain design (after Albu-Schaeffer et al. 2003, Petit and Albu-Schaeffer 2011).
//!
//! The generalised symmetric eigenproblem (K_phi + G) v = lambda M v is solved through the
//! Cholesky factor M = L L' and the cyclic Jacobi method on S = L^-1 (K_phi + G) L^-T =
//! U Lambda U'. With T = L^-T U (q = T eta): T' M T = I, T' (K_phi + G) T = Lambda. The
//! motor inertia B and the joint stiffness K_phi alone are in general not diagonal in these
//! coordinates; the design takes their modal diagonals b_i = [T' B T]_ii and
//! k_i = [T' K_phi T]_ii (see docs/control.md), and the tests check the damping actually
//! obtained on the coupled loop.

use crate::error::{Result, VsaError};

/// Most Jacobi sweeps (each n(n-1)/2 rotations); a symmetric matrix converges
/// quadratically, in well under 10 sweeps for n <= 20.
const MAX_SWEEPS: usize = 50;

/// Preallocated workspace of the modal decomposition of an n-joint robot.
#[derive(Clone, Debug)]
pub struct ModalWorkspace {
    n: usize,
    /// Cholesky factor L of M (lower, row-major n x n).
    l: Vec<f64>,
    /// S, then its eigenvalues on the diagonal.
    s: Vec<f64>,
    /// Eigenvectors U (columns).
    u: Vec<f64>,
    /// T = L^-T U (columns: mode shapes, M-normalised).
    pub t: Vec<f64>,
    /// L U = T^-T.
    pub t_inv_t: Vec<f64>,
    /// Modal eigenvalues lambda_i of (K_phi + G, M) (1/s^2).
    pub lambda: Vec<f64>,
    /// The modes in ascending order of lambda (stable labels for warm starts).
    pub order: Vec<usize>,
}

impl ModalWorkspace {
    /// A workspace for `n` joints.
    pub fn new(n: usize) -> Self {
        Self {
            n,
            l: vec![0.0; n * n],
            s: vec![0.0; n * n],
            u: vec![0.0; n * n],
            t: vec![0.0; n * n],
            t_inv_t: vec![0.0; n * n],
            lambda: vec![0.0; n],
            order: (0..n).collect(),
        }
    }

    /// Decomposes `mass` (M, symmetric positive definite) and `stiffness` (K_phi + G,
    /// symmetric), both row-major n x n. Errors: M not positive definite ("mass matrix"),
    /// non-finite entries, no convergence.
    pub fn decompose(&mut self, mass: &[f64], stiffness: &[f64]) -> Result<()> {
        let n = self.n;
        cholesky(mass, &mut self.l, n)?;
        // S = L^-1 K L^-T: solve L X = K (columns), then S' = L^-1 X' (S is symmetric).
        self.s.copy_from_slice(stiffness);
        forward_substitute_columns(&self.l, &mut self.s, n);
        transpose_in_place(&mut self.s, n);
        forward_substitute_columns(&self.l, &mut self.s, n);
        symmetrise(&mut self.s, n);
        jacobi(&mut self.s, &mut self.u, n)?;
        for i in 0..n {
            self.lambda[i] = self.s[i * n + i];
            self.order[i] = i;
        }
        // insertion sort of the mode labels by lambda (n is small; no allocation)
        for i in 1..n {
            let mut j = i;
            while j > 0 && self.lambda[self.order[j - 1]] > self.lambda[self.order[j]] {
                self.order.swap(j - 1, j);
                j -= 1;
            }
        }
        // T = L^-T U: back substitution L' T = U, column by column.
        self.t.copy_from_slice(&self.u);
        for c in 0..n {
            for i in (0..n).rev() {
                let mut x = self.t[i * n + c];
                for k in i + 1..n {
                    x -= self.l[k * n + i] * self.t[k * n + c];
                }
                self.t[i * n + c] = x / self.l[i * n + i];
            }
        }
        // T^-T = L U.
        for i in 0..n {
            for c in 0..n {
                let mut x = 0.0;
                for k in 0..=i {
                    x += self.l[i * n + k] * self.u[k * n + c];
                }
                self.t_inv_t[i * n + c] = x;
            }
        }
        Ok(())
    }

    /// [T' T]_ii: the modal diagonal of the identity (for a uniform spring damping).
    pub fn modal_diagonal_ones(&self, i: usize) -> f64 {
        let n = self.n;
        (0..n).map(|j| self.t[j * n + i] * self.t[j * n + i]).sum()
    }

    /// [T' D T]_ii for a diagonal D given by its entries `d`.
    pub fn modal_diagonal(&self, d: &[f64], i: usize) -> f64 {
        let n = self.n;
        (0..n)
            .map(|j| d[j] * self.t[j * n + i] * self.t[j * n + i])
            .sum()
    }
}

fn cholesky(a: &[f64], l: &mut [f64], n: usize) -> Result<()> {
    l.fill(0.0);
    for i in 0..n {
        for j in 0..=i {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            if i == j {
                if s.is_nan() || s <= 0.0 || !s.is_finite() {
                    return Err(VsaError::Invalid {
                        name: "mass matrix",
                        value: s,
                        valid: "must be symmetric positive definite (Cholesky pivot > 0)",
                    });
                }
                l[i * n + i] = s.sqrt();
            } else {
                l[i * n + j] = s / l[j * n + j];
            }
        }
    }
    Ok(())
}

/// Solves L X = B in place for every column of B (row-major n x n).
fn forward_substitute_columns(l: &[f64], b: &mut [f64], n: usize) {
    for c in 0..n {
        for i in 0..n {
            let mut x = b[i * n + c];
            for k in 0..i {
                x -= l[i * n + k] * b[k * n + c];
            }
            b[i * n + c] = x / l[i * n + i];
        }
    }
}

fn transpose_in_place(a: &mut [f64], n: usize) {
    for i in 0..n {
        for j in i + 1..n {
            a.swap(i * n + j, j * n + i);
        }
    }
}

fn symmetrise(a: &mut [f64], n: usize) {
    for i in 0..n {
        for j in i + 1..n {
            let m = 0.5 * (a[i * n + j] + a[j * n + i]);
            a[i * n + j] = m;
            a[j * n + i] = m;
        }
    }
}

/// Cyclic Jacobi: diagonalises the symmetric `a` in place (eigenvalues on its diagonal),
/// eigenvectors into the columns of `v`.
fn jacobi(a: &mut [f64], v: &mut [f64], n: usize) -> Result<()> {
    v.fill(0.0);
    for i in 0..n {
        v[i * n + i] = 1.0;
    }
    if jacobi_sweeps(a, v, n, MAX_SWEEPS)? {
        return Ok(());
    }
    Err(VsaError::NoConvergence {
        what: "Jacobi eigenvalue sweeps",
        iterations: MAX_SWEEPS as u32,
        residual: f64::NAN,
    })
}

/// At most `max_sweeps` cyclic Jacobi sweeps on the symmetric `a`, the rotations
/// accumulated onto the columns of `v`; `Ok(true)` when the off-diagonal norm fell to
/// 1e-15 of the norm of `a`.
///
/// Each rotation J (c, s at p < q, t = s / c the smaller root of t^2 + 2 theta t - 1 = 0,
/// theta = (a_qq - a_pp) / (2 a_pq)) annihilates a_pq of A' = J' A J: a'_pp = a_pp - t a_pq,
/// a'_qq = a_qq + t a_pq, a'_pq = 0 and, for k != p, q, a'_kp = c a_kp - s a_kq,
/// a'_kq = s a_kp + c a_kq (Golub and Van Loan, Sec. 8.5). A is symmetric, so rows p and
/// q (contiguous) carry those values and the columns are copied from them; V is rotated
/// as its transpose (rows, contiguous): n-long loops without index arithmetic.
fn jacobi_sweeps(a: &mut [f64], v: &mut [f64], n: usize, max_sweeps: usize) -> Result<bool> {
    let norm: f64 = a.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !norm.is_finite() {
        return Err(VsaError::NonFinite {
            name: "stiffness matrix",
            value: norm,
        });
    }
    transpose_in_place(v, n);
    let mut converged = false;
    for sweep in 0..=max_sweeps {
        let mut off2 = 0.0;
        for i in 0..n {
            for x in &a[i * n + i + 1..(i + 1) * n] {
                off2 += x * x;
            }
        }
        let off = (2.0 * off2).sqrt();
        if off <= 1e-15 * norm || off == 0.0 {
            converged = true;
            break;
        }
        if sweep == max_sweeps {
            break;
        }
        for p in 0..n {
            for q in p + 1..n {
                let apq = a[p * n + q];
                if apq == 0.0 {
                    continue;
                }
                let (app, aqq) = (a[p * n + p], a[q * n + q]);
                let theta = (aqq - app) / (2.0 * apq);
                let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
                let t = if theta == 0.0 { 1.0 } else { t };
                let c = 1.0 / (t * t + 1.0).sqrt();
                let s = t * c;
                rotate_rows(a, n, p, q, c, s);
                a[p * n + p] = app - t * apq;
                a[q * n + q] = aqq + t * apq;
                a[p * n + q] = 0.0;
                a[q * n + p] = 0.0;
                for k in 0..n {
                    if k != p && k != q {
                        a[k * n + p] = a[p * n + k];
                        a[k * n + q] = a[q * n + k];
                    }
                }
                rotate_rows(v, n, p, q, c, s);
            }
        }
    }
    transpose_in_place(v, n);
    Ok(converged)
}

/// Rows p < q of the row-major n x n `m`: (r_p, r_q) := (c r_p - s r_q, s r_p + c r_q).
#[inline(always)]
fn rotate_rows(m: &mut [f64], n: usize, p: usize, q: usize, c: f64, s: f64) {
    let (lo, hi) = m.split_at_mut(q * n);
    let (rp, rq) = (&mut lo[p * n..(p + 1) * n], &mut hi[..n]);
    for (x, y) in rp.iter_mut().zip(rq.iter_mut()) {
        let (xp, xq) = (*x, *y);
        *x = c * xp - s * xq;
        *y = s * xp + c * xq;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn decomposition_diagonalises_mass_and_stiffness() {
        for n in [4, 7] {
            decomposition_diagonalises(n);
        }
    }

    fn decomposition_diagonalises(n: usize) {
        // a random SPD M and a symmetric K
        let mut seed = 7u64;
        let mut rnd = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        let a = DMatrix::from_fn(n, n, |_, _| rnd());
        let m = &a * a.transpose() + DMatrix::identity(n, n) * 0.5;
        let b = DMatrix::from_fn(n, n, |_, _| rnd());
        let k = (&b + b.transpose()) * 50.0 + DMatrix::identity(n, n) * 400.0;
        let row = |x: &DMatrix<f64>| (0..n * n).map(|i| x[(i / n, i % n)]).collect::<Vec<_>>();
        let mut ws = ModalWorkspace::new(n);
        ws.decompose(&row(&m), &row(&k)).unwrap();
        let t = DMatrix::from_row_slice(n, n, &ws.t);
        let tm = t.transpose() * &m * &t;
        let tk = t.transpose() * &k * &t;
        for i in 0..n {
            for j in 0..n {
                let id = if i == j { 1.0 } else { 0.0 };
                assert!((tm[(i, j)] - id).abs() < 1e-12, "T'MT {i}{j}");
                let lam = if i == j { ws.lambda[i] } else { 0.0 };
                assert!((tk[(i, j)] - lam).abs() < 1e-9 * 400.0, "T'KT {i}{j}");
            }
        }
        // T^-T really is the inverse transpose
        let tit = DMatrix::from_row_slice(n, n, &ws.t_inv_t);
        let should_be_id = tit.transpose() * &t;
        assert!((should_be_id - DMatrix::identity(n, n)).norm() < 1e-12);
        // the eigenvalues are nalgebra's generalised ones
        let l = m.clone().cholesky().unwrap().l();
        let li = l.clone().try_inverse().unwrap();
        let s = &li * &k * li.transpose();
        let mut ours = ws.lambda.clone();
        ours.sort_by(f64::total_cmp);
        let mut theirs: Vec<f64> = s.symmetric_eigenvalues().iter().copied().collect();
        theirs.sort_by(f64::total_cmp);
        for (a, b) in ours.iter().zip(&theirs) {
            assert!((a - b).abs() < 1e-10 * b.abs());
        }
    }

    #[test]
    fn an_indefinite_mass_matrix_is_a_typed_error() {
        let mut ws = ModalWorkspace::new(2);
        let m = [1.0, 2.0, 2.0, 1.0];
        assert!(matches!(
            ws.decompose(&m, &[1.0, 0.0, 0.0, 1.0]),
            Err(VsaError::Invalid {
                name: "mass matrix",
                ..
            })
        ));
        let nan = [f64::NAN, 0.0, 0.0, 1.0];
        assert!(ws.decompose(&nan, &[1.0, 0.0, 0.0, 1.0]).is_err());
    }
}
