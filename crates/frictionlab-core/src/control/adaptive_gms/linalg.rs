//! The small dense linear algebra the compensator needs once, at construction: Γ_slip's
//! eigen-decomposition (the laws run diagonal in its eigenbasis) and a positive-definiteness test.

use super::MAX_ORDER;

/// Eigen-decomposition of the leading n×n block of a symmetric matrix by cyclic Jacobi rotations:
/// `(Q, λ)` with `a = Q diag(λ) Qᵀ`. A pair is rotated while `|a_ij| > ε √|a_ii a_jj|`, the
/// criterion that keeps the small eigenvalues of a graded matrix (Γ_slip spans ~17 decades)
/// accurate relative to themselves.
pub(super) fn symmetric_eigen(
    a: &[[f64; MAX_ORDER]; MAX_ORDER],
    n: usize,
) -> ([[f64; MAX_ORDER]; MAX_ORDER], [f64; MAX_ORDER]) {
    let mut a = *a;
    let mut q = [[0.0; MAX_ORDER]; MAX_ORDER];
    for (i, row) in q.iter_mut().enumerate().take(n) {
        row[i] = 1.0;
    }
    for _sweep in 0..64 {
        let mut rotated = false;
        for i in 0..n {
            for j in i + 1..n {
                let aij = a[i][j];
                if aij.abs() <= f64::EPSILON * crate::math::sqrt((a[i][i] * a[j][j]).abs()) {
                    continue;
                }
                rotated = true;
                let theta = (a[j][j] - a[i][i]) / (2.0 * aij);
                let t = theta.signum() / (theta.abs() + crate::math::sqrt(theta * theta + 1.0));
                let c = 1.0 / crate::math::sqrt(t * t + 1.0);
                let sn = t * c;
                for row in a.iter_mut().take(n) {
                    let (ki, kj) = (row[i], row[j]);
                    row[i] = c * ki - sn * kj;
                    row[j] = sn * ki + c * kj;
                }
                for k in 0..n {
                    let (ik, jk) = (a[i][k], a[j][k]);
                    a[i][k] = c * ik - sn * jk;
                    a[j][k] = sn * ik + c * jk;
                }
                a[i][j] = 0.0;
                a[j][i] = 0.0;
                for row in q.iter_mut().take(n) {
                    let (ki, kj) = (row[i], row[j]);
                    row[i] = c * ki - sn * kj;
                    row[j] = sn * ki + c * kj;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut lambda = [0.0; MAX_ORDER];
    for (l, v) in lambda.iter_mut().enumerate().take(n) {
        *v = a[l][l];
    }
    (q, lambda)
}

/// Inverse of the leading n×n block of a symmetric matrix by Cholesky; `None` unless positive definite.
pub(super) fn spd_inverse(a: &[[f64; MAX_ORDER]; MAX_ORDER], n: usize) -> Option<[[f64; MAX_ORDER]; MAX_ORDER]> {
    let mut l = [[0.0; MAX_ORDER]; MAX_ORDER];
    for i in 0..n {
        for j in 0..=i {
            let mut sum = a[i][j];
            for k in 0..j {
                sum -= l[i][k] * l[j][k];
            }
            if i == j {
                if !(sum > 0.0) {
                    return None;
                }
                l[i][i] = crate::math::sqrt(sum);
            } else {
                l[i][j] = sum / l[j][j];
            }
        }
    }
    // solve L Lᵀ X = I column by column
    let mut inv = [[0.0; MAX_ORDER]; MAX_ORDER];
    for c in 0..n {
        let mut y = [0.0; MAX_ORDER];
        for i in 0..n {
            let mut sum = if i == c { 1.0 } else { 0.0 };
            for k in 0..i {
                sum -= l[i][k] * y[k];
            }
            y[i] = sum / l[i][i];
        }
        for i in (0..n).rev() {
            let mut sum = y[i];
            for k in i + 1..n {
                sum -= l[k][i] * inv[k][c];
            }
            inv[i][c] = sum / l[i][i];
        }
    }
    Some(inv)
}
