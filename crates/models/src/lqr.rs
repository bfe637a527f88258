//! Continuous-time LQR by the matrix sign function (thesis 2.3, 3.2.2).

use nalgebra::DMatrix;

/// Errors of the Riccati solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LqrError {
    /// Matrix shapes do not fit `A (n x n), B (n x m), Q (n x n), R (m x m)`.
    #[error("LQR shapes do not fit: A {a:?}, B {b:?}, Q {q:?}, R {r:?}")]
    Shape {
        /// Shape of A.
        a: (usize, usize),
        /// Shape of B.
        b: (usize, usize),
        /// Shape of Q.
        q: (usize, usize),
        /// Shape of R.
        r: (usize, usize),
    },
    /// R is not invertible, or the iteration met a singular matrix.
    #[error("singular matrix in the Riccati solve ({0})")]
    Singular(&'static str),
    /// The sign iteration did not converge (no stabilising solution).
    #[error("the Riccati solve did not converge: (A, B) may not be stabilisable or (A, Q) not detectable")]
    NoConvergence,
}

/// The stabilising solution `K` of the algebraic Riccati equation
/// `K A + A^T K - K B R^-1 B^T K + Q = 0`, and the gain `H = R^-1 B^T K`
/// of `u = -H x` (thesis notation, section 2.3).
///
/// Solved with the matrix sign function of the Hamiltonian
/// `[[A, -B R^-1 B^T], [-Q, -A^T]]` (Newton iteration with determinant
/// scaling), then `K` from the stable invariant subspace.
///
/// # Errors
/// [`LqrError`] on bad shapes, singular `R`, or no stabilising solution.
pub fn care(
    a: &DMatrix<f64>,
    b: &DMatrix<f64>,
    q: &DMatrix<f64>,
    r: &DMatrix<f64>,
) -> Result<(DMatrix<f64>, DMatrix<f64>), LqrError> {
    let n = a.nrows();
    let m = b.ncols();
    if a.ncols() != n || b.nrows() != n || q.shape() != (n, n) || r.shape() != (m, m) {
        return Err(LqrError::Shape { a: a.shape(), b: b.shape(), q: q.shape(), r: r.shape() });
    }
    let r_inv = r.clone().try_inverse().ok_or(LqrError::Singular("R"))?;
    let g = b * &r_inv * b.transpose();
    let mut h = DMatrix::zeros(2 * n, 2 * n);
    h.view_mut((0, 0), (n, n)).copy_from(a);
    h.view_mut((0, n), (n, n)).copy_from(&(-&g));
    h.view_mut((n, 0), (n, n)).copy_from(&(-q));
    h.view_mut((n, n), (n, n)).copy_from(&(-a.transpose()));
    let mut z = h;
    let mut converged = false;
    for _ in 0..100 {
        let zi = z.clone().try_inverse().ok_or(LqrError::Singular("Hamiltonian iterate"))?;
        let det = z.determinant().abs();
        let c = if det > 0.0 { det.powf(-1.0 / (2 * n) as f64) } else { 1.0 };
        let next = (&z * c + &zi / c) * 0.5;
        let delta = (&next - &z).norm() / next.norm().max(1.0);
        z = next;
        if delta < 1e-13 {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(LqrError::NoConvergence);
    }
    // [W12; W22 + I] K = -[W11 + I; W21]
    let w11 = z.view((0, 0), (n, n)).into_owned();
    let w12 = z.view((0, n), (n, n)).into_owned();
    let w21 = z.view((n, 0), (n, n)).into_owned();
    let w22 = z.view((n, n), (n, n)).into_owned();
    let eye = DMatrix::<f64>::identity(n, n);
    let mut lhs = DMatrix::zeros(2 * n, n);
    lhs.view_mut((0, 0), (n, n)).copy_from(&w12);
    lhs.view_mut((n, 0), (n, n)).copy_from(&(&w22 + &eye));
    let mut rhs = DMatrix::zeros(2 * n, n);
    rhs.view_mut((0, 0), (n, n)).copy_from(&(-(&w11 + &eye)));
    rhs.view_mut((n, 0), (n, n)).copy_from(&(-&w21));
    let svd = lhs.svd(true, true);
    let k = svd.solve(&rhs, 1e-12).map_err(|_| LqrError::Singular("invariant subspace"))?;
    let k = (&k + k.transpose()) * 0.5;
    let gain = &r_inv * b.transpose() * &k;
    Ok((k, gain))
}

/// Residual `||K A + A^T K - K B R^-1 B^T K + Q||_F` of a Riccati solution.
pub fn care_residual(a: &DMatrix<f64>, b: &DMatrix<f64>, q: &DMatrix<f64>, r: &DMatrix<f64>, k: &DMatrix<f64>) -> f64 {
    let r_inv = r.clone().try_inverse().unwrap_or_else(|| DMatrix::from_element(1, 1, f64::NAN));
    (k * a + a.transpose() * k - k * b * r_inv * b.transpose() * k + q).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Thesis 3.2.2: double integrator, Q = I, R = 1 gives K = [[sqrt3, 1], [1, sqrt3]].
    #[test]
    fn double_integrator_gain_is_closed_form() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        let q = DMatrix::identity(2, 2);
        let r = DMatrix::identity(1, 1);
        let (k, h) = care(&a, &b, &q, &r).unwrap();
        let s3 = 3f64.sqrt();
        let expect = DMatrix::from_row_slice(2, 2, &[s3, 1.0, 1.0, s3]);
        assert!((&k - &expect).norm() < 1e-10, "K = {k}");
        assert!((h[(0, 0)] - 1.0).abs() < 1e-10 && (h[(0, 1)] - s3).abs() < 1e-10, "H = {h}");
        assert!(care_residual(&a, &b, &q, &r, &k) < 1e-9);
    }

    #[test]
    fn scalar_riccati() {
        // a = 1, b = 1, q = 1, r = 1: k^2 - 2k - 1 = 0, k = 1 + sqrt2
        let one = DMatrix::identity(1, 1);
        let (k, _) = care(&one, &one, &one, &one).unwrap();
        assert!((k[(0, 0)] - (1.0 + 2f64.sqrt())).abs() < 1e-10);
    }

    #[test]
    fn bad_shapes_are_errors() {
        let a = DMatrix::identity(2, 2);
        let b = DMatrix::zeros(3, 1);
        assert!(matches!(care(&a, &b, &a, &DMatrix::identity(1, 1)), Err(LqrError::Shape { .. })));
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
        assert!(matches!(care(&a, &b, &a, &DMatrix::zeros(1, 1)), Err(LqrError::Singular("R"))));
    }
}
