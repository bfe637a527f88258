//! Zero-order-hold discretisation of a continuous linear model.

use nalgebra::DMatrix;

/// Zero-order-hold (exact sampling with piecewise-constant input) of
/// `x' = A x + B u` at step `dt`: returns `(Ad, Bd)` with
/// `Ad = exp(A dt)` and `Bd = (integral_0^dt exp(A s) ds) B`.
///
/// Both come from one matrix exponential of the augmented matrix
/// `[[A, B], [0, 0]] dt` (Van Loan), whose top blocks are `Ad` and `Bd`.
///
/// # Panics
/// If `A` is not square or `B` has a different number of rows.
///
/// ```
/// use nalgebra::DMatrix;
/// // Double integrator: Ad = [[1, dt], [0, 1]], Bd = [dt^2/2, dt].
/// let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]);
/// let b = DMatrix::from_row_slice(2, 1, &[0.0, 1.0]);
/// let (ad, bd) = vfguide_synth::zoh(&a, &b, 0.5);
/// assert!((ad[(0, 1)] - 0.5).abs() < 1e-14);
/// assert!((bd[(0, 0)] - 0.125).abs() < 1e-14 && (bd[(1, 0)] - 0.5).abs() < 1e-14);
/// ```
pub fn zoh(a: &DMatrix<f64>, b: &DMatrix<f64>, dt: f64) -> (DMatrix<f64>, DMatrix<f64>) {
    let n = a.nrows();
    let m = b.ncols();
    assert_eq!(a.ncols(), n, "A must be square");
    assert_eq!(b.nrows(), n, "B must have as many rows as A");
    let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
    aug.view_mut((0, 0), (n, n)).copy_from(&(a * dt));
    aug.view_mut((0, n), (n, m)).copy_from(&(b * dt));
    let e = aug.exp();
    (e.view((0, 0), (n, n)).into_owned(), e.view((0, n), (n, m)).into_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// First-order lag x' = -x/T + u/T: Ad = e^{-dt/T}, Bd = 1 - e^{-dt/T}.
    #[test]
    fn first_order_lag_is_exact() {
        let t = 2.0;
        let a = DMatrix::from_element(1, 1, -1.0 / t);
        let b = DMatrix::from_element(1, 1, 1.0 / t);
        let (ad, bd) = zoh(&a, &b, 0.3);
        let e = (-0.3f64 / t).exp();
        assert!((ad[(0, 0)] - e).abs() < 1e-15);
        assert!((bd[(0, 0)] - (1.0 - e)).abs() < 1e-15);
    }

    /// Two half steps compose to one full step (semigroup property).
    #[test]
    fn half_steps_compose() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -1.6]);
        let b = DMatrix::from_row_slice(2, 1, &[0.0, 4.0]);
        let (a1, b1) = zoh(&a, &b, 0.2);
        let (ah, bh) = zoh(&a, &b, 0.1);
        let a2 = &ah * &ah;
        let b2 = &ah * &bh + &bh;
        assert!((a1 - a2).amax() < 1e-14);
        assert!((b1 - b2).amax() < 1e-14);
    }
}
