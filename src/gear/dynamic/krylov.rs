//! Restarted GMRES for the periodic steady-state equations (dense vectors, operator given as a
//! closure). faer 0.24 ships CG, BiCGStab and LSMR but no GMRES; GMRES is used because its
//! residual decreases monotonically, which matters near resonances where the periodic operator
//! is far from the identity.

/// Outcome of a solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GmresInfo {
    pub iterations: usize,
    /// Final ||b - A x|| / ||b||.
    pub rel_residual: f64,
    pub converged: bool,
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Solve `A x = b` starting from `x` (overwritten). `apply(v, out)` computes out = A v.
pub fn gmres(
    apply: &mut dyn FnMut(&[f64], &mut [f64]),
    b: &[f64],
    x: &mut [f64],
    rel_tol: f64,
    restart: usize,
    max_iter: usize,
) -> GmresInfo {
    let n = b.len();
    let bnorm = norm(b).max(1e-300);
    let m = restart.max(1);
    let mut total = 0;
    let mut ax = vec![0.0; n];
    let mut w = vec![0.0; n];
    loop {
        apply(x, &mut ax);
        let r: Vec<f64> = b.iter().zip(&ax).map(|(bi, ai)| bi - ai).collect();
        let beta = norm(&r);
        // A non-finite residual cannot improve: report it unconverged (never index past the
        // basis, never loop).
        if !(beta.is_finite() && bnorm.is_finite()) || beta / bnorm <= rel_tol || total >= max_iter
        {
            return GmresInfo {
                iterations: total,
                rel_residual: beta / bnorm,
                converged: beta / bnorm <= rel_tol,
            };
        }
        let mut v: Vec<Vec<f64>> = Vec::with_capacity(m + 1);
        v.push(r.iter().map(|ri| ri / beta).collect());
        let mut h = vec![vec![0.0; m]; m + 1];
        let (mut cs, mut sn) = (vec![0.0; m], vec![0.0; m]);
        let mut g = vec![0.0; m + 1];
        g[0] = beta;
        let mut k_used = 0;
        for k in 0..m {
            apply(&v[k], &mut w);
            // Modified Gram-Schmidt, twice for robustness.
            for _ in 0..2 {
                for (j, vj) in v.iter().enumerate() {
                    let hj = dot(&w, vj);
                    h[j][k] += hj;
                    for (wi, vi) in w.iter_mut().zip(vj) {
                        *wi -= hj * vi;
                    }
                }
            }
            let hn = norm(&w);
            h[k + 1][k] = hn;
            for j in 0..k {
                let t = cs[j] * h[j][k] + sn[j] * h[j + 1][k];
                h[j + 1][k] = -sn[j] * h[j][k] + cs[j] * h[j + 1][k];
                h[j][k] = t;
            }
            let d = (h[k][k] * h[k][k] + h[k + 1][k] * h[k + 1][k])
                .sqrt()
                .max(1e-300);
            cs[k] = h[k][k] / d;
            sn[k] = h[k + 1][k] / d;
            h[k][k] = d;
            h[k + 1][k] = 0.0;
            g[k + 1] = -sn[k] * g[k];
            g[k] *= cs[k];
            k_used = k + 1;
            total += 1;
            if hn > 1e-300 {
                v.push(w.iter().map(|wi| wi / hn).collect());
            }
            // Also stop on NaN, when no basis vector was pushed.
            if g[k + 1].abs() / bnorm <= rel_tol || hn.is_nan() || hn <= 1e-300 || total >= max_iter
            {
                break;
            }
        }
        // Back substitution and update.
        let mut y = vec![0.0; k_used];
        for i in (0..k_used).rev() {
            let s: f64 = (i + 1..k_used).map(|j| h[i][j] * y[j]).sum();
            y[i] = (g[i] - s) / h[i][i];
        }
        for (j, yj) in y.iter().enumerate() {
            for (xi, vi) in x.iter_mut().zip(&v[j]) {
                *xi += yj * vi;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_nonsymmetric_system_to_tolerance() {
        // A = I + 0.9 * (cyclic shift) + diag: well posed, nonsymmetric.
        let n = 50;
        let mut apply = |v: &[f64], out: &mut [f64]| {
            for i in 0..n {
                out[i] = (2.0 + (i as f64 * 0.1).sin()) * v[i] + 0.9 * v[(i + 1) % n];
            }
        };
        let b: Vec<f64> = (0..n).map(|i| (i as f64).cos()).collect();
        let mut x = vec![0.0; n];
        let info = gmres(&mut apply, &b, &mut x, 1e-12, 10, 500);
        assert!(info.converged, "{info:?}");
        let mut ax = vec![0.0; n];
        apply(&x, &mut ax);
        let err = ax
            .iter()
            .zip(&b)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-10, "{err}");
    }

    /// A NaN operator (the fuzzed 1e308 Hz speed) ends unconverged instead of indexing past
    /// the Krylov basis.
    #[test]
    fn non_finite_operator_returns_unconverged() {
        let mut apply = |v: &[f64], out: &mut [f64]| {
            for (o, x) in out.iter_mut().zip(v) {
                *o = f64::NAN * x;
            }
        };
        let b = vec![1.0; 8];
        let mut x = vec![0.0; 8];
        let info = gmres(&mut apply, &b, &mut x, 1e-12, 4, 100);
        assert!(!info.converged, "{info:?}");
        assert!(info.iterations <= 100);
    }
}
