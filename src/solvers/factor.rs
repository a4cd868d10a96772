//! The factorization interface the drivers (statics, modes, nonlinear) use: analyse a
//! [`Pattern`] once, factor values many times, solve one or many right-hand sides.
//!
//! faer's sparse Cholesky (supernodal or simplicial, chosen by faer from the flop count) with a
//! METIS nested-dissection ordering ([`super::ordering`]) for matrices of order >=
//! [`ND_MIN_ORDER`](super::ordering::ND_MIN_ORDER), AMD below. The same symbolic analysis
//! serves the positive definite L L^T (statics) and the indefinite L D L^T of K - sigma M
//! (shift-invert and Sturm counts in the modal solver).

use super::ordering::{self, Ordering};
use crate::assembly::Pattern;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymbolicCholesky, SymbolicCholeskyRaw,
    SymmetricOrdering,
};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMat};
use faer::{Mat, Par, Side};
use std::sync::Arc;

/// Why a factorization failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FactorError {
    /// Non-positive pivot at this (unpermuted) free-set equation.
    #[error("matrix not positive definite at equation {equation}")]
    NotPositiveDefinite { equation: usize },
    #[error("{0}")]
    Other(String),
}

/// Symbolic analysis of a pattern (ordering, elimination tree, supernodes), shared cheaply.
#[derive(Clone, Debug)]
pub struct SymbolicFactor {
    /// Shared: every factor keeps a handle to its analysis, and a deep copy of the pattern per
    /// factorization cost a copy and fresh pages of nnz indices each time.
    sym: Arc<SymbolicSparseColMat<usize>>,
    inner: Arc<SymbolicCholesky<usize>>,
    ordering: Ordering,
}

/// A numeric Cholesky factor L L^T = P A P^T.
#[derive(Clone, Debug)]
pub struct SymmetricFactor {
    symbolic: SymbolicFactor,
    l_values: Vec<f64>,
}

/// Below this order the modal solver's factorizations (L D L^T), solves and Lanczos kernels
/// run sequentially: a second thread in faer's kernels made them slower, or no faster, on the
/// shared 2-core
/// machine (hexa8 cube, 20 modes, whole run, wall s, 1 vs 2 threads, load ~6: 3,630 DOF 0.17
/// vs 0.16; 11,520 DOF 0.78 vs 0.82; 26,460 DOF 2.91 vs 3.07; 50,700 DOF 7.09 vs 7.36;
/// 86,490 DOF 15.46 vs 16.15; docs/PERFORMANCE.md). The modal solver uses the second thread
/// for its Sturm factorization instead ([`super::lanczos`]).
pub const PAR_MIN_ORDER: usize = 250_000;

/// Below this order a lone L L^T factorization and its solves (statics, SOL 106, compliance,
/// gearbox support) run sequentially. Measured on the hexa8 cube, SOL 101, release, idle
/// 2-core machine, factor / solve s, 1 vs 2 threads: 11,520 DOF 0.15 / 0.050 vs 0.20 / 0.030;
/// 26,460 DOF 0.55 / 0.114 vs 0.58 / 0.080; 50,700 DOF 1.51-1.64 / 0.23 vs 1.46 / 0.17;
/// 104,544 DOF 5.68 / 0.52 vs 4.64 / 0.37. (The modal threshold [`PAR_MIN_ORDER`] is higher
/// because the modal solver spends its second thread on the Sturm factorization.)
pub const LONE_PAR_MIN_ORDER: usize = 20_000;

/// The rayon pool from order `min` up, else sequential. faer hangs with Par::rayon(1)
/// (docs/SOLVERS.md), so one thread is Par::Seq.
fn pool_from(min: usize, n: usize) -> Par {
    if n < min {
        return Par::Seq;
    }
    match rayon::current_num_threads() {
        0 | 1 => Par::Seq,
        t => Par::rayon(t),
    }
}

/// faer parallelism of the modal solver's kernels for order `n` (from [`PAR_MIN_ORDER`] up).
pub fn par_for(n: usize) -> Par {
    pool_from(PAR_MIN_ORDER, n)
}

impl SymbolicFactor {
    /// Analyse with the default ordering (nested dissection, AMD for small matrices).
    pub fn analyze(pattern: &Pattern) -> Result<Self, FactorError> {
        Self::analyze_with(pattern, Ordering::default())
    }

    /// Analyse with a chosen ordering.
    pub fn analyze_with(pattern: &Pattern, ordering: Ordering) -> Result<Self, FactorError> {
        let sym = pattern.symbolic();
        let ordering = if pattern.n() < ordering::ND_MIN_ORDER {
            Ordering::Amd
        } else {
            ordering
        };
        let perm = match ordering {
            Ordering::NestedDissection => Some(
                ordering::nested_dissection(pattern)
                    .map_err(|e| FactorError::Other(e.to_string()))?,
            ),
            Ordering::Amd => None,
        };
        let ord = match &perm {
            Some(p) => SymmetricOrdering::Custom(faer::perm::PermRef::new_checked(
                &p.fwd,
                &p.inv,
                pattern.n(),
            )),
            None => SymmetricOrdering::Amd,
        };
        let inner = factorize_symbolic_cholesky(
            sym.as_ref(),
            Side::Lower,
            ord,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| FactorError::Other(format!("{e:?}")))?;
        Ok(SymbolicFactor {
            sym: Arc::new(sym),
            inner: Arc::new(inner),
            ordering,
        })
    }

    /// The ordering actually used.
    pub fn ordering(&self) -> Ordering {
        self.ordering
    }

    /// Order of the matrix.
    pub fn n(&self) -> usize {
        self.sym.nrows()
    }

    /// Numeric L D L^T factorization (no pivoting) of the symmetric, possibly indefinite
    /// matrix `values` (lower triangle on the analysed pattern), e.g. K - sigma M.
    pub fn factor_ldlt(&self, values: &[f64]) -> Result<LdltFactor, FactorError> {
        let a = SparseColMatRef::new((*self.sym).as_ref(), values);
        let mut l_values = vec![0.0; self.inner.len_val()];
        let p = par_for(self.n());
        let mut mem = MemBuffer::new(
            self.inner
                .factorize_numeric_ldlt_scratch::<f64>(p, Default::default()),
        );
        let r = self.inner.factorize_numeric_ldlt(
            &mut l_values,
            a,
            Side::Lower,
            Default::default(),
            p,
            MemStack::new(&mut mem),
            Default::default(),
        );
        if let Err(faer::linalg::cholesky::ldlt::factor::LdltError::ZeroPivot { index }) = r {
            // Same index conventions as the L L^T error (1-based simplicial, 0-based
            // supernodal; see `factor`).
            let k = match self.inner.raw() {
                SymbolicCholeskyRaw::Simplicial(_) => index.saturating_sub(1),
                SymbolicCholeskyRaw::Supernodal(_) => index,
            };
            return Err(FactorError::NotPositiveDefinite {
                equation: self.original_index(k),
            });
        }
        let d = diagonal_of(&self.inner, &l_values);
        Ok(LdltFactor {
            symbolic: self.clone(),
            l_values,
            d,
        })
    }

    fn original_index(&self, k: usize) -> usize {
        match self.inner.perm() {
            Some(perm) => perm.arrays().0.get(k).copied().unwrap_or(k),
            None => k,
        }
    }

    /// Numeric factorization of `values` (lower triangle on the analysed pattern).
    pub fn factor(&self, values: &[f64]) -> Result<SymmetricFactor, FactorError> {
        let a = SparseColMatRef::new((*self.sym).as_ref(), values);
        let mut l_values = vec![0.0; self.inner.len_val()];
        let p = pool_from(LONE_PAR_MIN_ORDER, self.n());
        let mut mem = MemBuffer::new(
            self.inner
                .factorize_numeric_llt_scratch::<f64>(p, Default::default()),
        );
        let r = self.inner.factorize_numeric_llt(
            &mut l_values,
            a,
            Side::Lower,
            Default::default(),
            p,
            MemStack::new(&mut mem),
            Default::default(),
        );
        if let Err(e) = r {
            return Err(match e {
                faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => {
                    // faer 0.24 reports the permuted column 1-based from the simplicial
                    // kernel and 0-based from the supernodal one; row i of P A P^T is row
                    // fwd[i] of A.
                    let k = match self.inner.raw() {
                        SymbolicCholeskyRaw::Simplicial(_) => index.saturating_sub(1),
                        SymbolicCholeskyRaw::Supernodal(_) => index,
                    };
                    FactorError::NotPositiveDefinite {
                        equation: self.original_index(k),
                    }
                }
            });
        }
        Ok(SymmetricFactor {
            symbolic: self.clone(),
            l_values,
        })
    }

    /// Nonzeros of L.
    pub fn nnz_l(&self) -> usize {
        self.inner.len_val()
    }
}

impl SymmetricFactor {
    /// Analyse and factor in one go.
    pub fn new(pattern: &Pattern, values: &[f64]) -> Result<Self, FactorError> {
        SymbolicFactor::analyze(pattern)?.factor(values)
    }

    pub fn n(&self) -> usize {
        self.symbolic.sym.nrows()
    }

    /// Solve A x = b for one right-hand side.
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let mut m = Mat::<f64>::from_fn(b.len(), 1, |i, _| b[i]);
        self.solve_in_place(&mut m);
        (0..b.len()).map(|i| m[(i, 0)]).collect()
    }

    /// Solve A X = B in place for a block of right-hand sides.
    pub fn solve_in_place(&self, b: &mut Mat<f64>) {
        let p = pool_from(LONE_PAR_MIN_ORDER, self.n());
        let llt = faer::sparse::linalg::cholesky::LltRef::new(&self.symbolic.inner, &self.l_values);
        let mut mem = MemBuffer::new(
            self.symbolic
                .inner
                .solve_in_place_scratch::<f64>(b.ncols(), p),
        );
        llt.solve_in_place_with_conj(faer::Conj::No, b.as_mut(), p, MemStack::new(&mut mem));
    }
}

/// D of an L D L^T factor, in factor (permuted) order. Simplicial storage keeps D_k as the
/// first entry of column k; supernodal storage keeps it on the diagonal of each supernode's
/// dense column-major block (rows = supernode columns + its off-diagonal pattern).
fn diagonal_of(s: &SymbolicCholesky<usize>, l: &[f64]) -> Vec<f64> {
    match s.raw() {
        SymbolicCholeskyRaw::Simplicial(sp) => {
            let cp = sp.col_ptr();
            (0..s.nrows()).map(|k| l[cp[k]]).collect()
        }
        SymbolicCholeskyRaw::Supernodal(sn) => {
            let mut d = Vec::with_capacity(s.nrows());
            let (b, e) = (sn.supernode_begin(), sn.supernode_end());
            let (cpv, cpr) = (sn.col_ptr_for_val(), sn.col_ptr_for_row_idx());
            for k in 0..sn.n_supernodes() {
                let ncols = e[k] - b[k];
                let nrows = ncols + (cpr[k + 1] - cpr[k]);
                for j in 0..ncols {
                    d.push(l[cpv[k] + j * nrows + j]);
                }
            }
            d
        }
    }
}

/// Inertia of a symmetric matrix: counts of negative, zero and positive eigenvalues.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
pub struct Inertia {
    pub negative: usize,
    pub zero: usize,
    pub positive: usize,
}

/// A numeric L D L^T = P A P^T factor (unit lower L, diagonal D, no pivoting).
#[derive(Clone, Debug)]
pub struct LdltFactor {
    symbolic: SymbolicFactor,
    l_values: Vec<f64>,
    d: Vec<f64>,
}

impl LdltFactor {
    pub fn n(&self) -> usize {
        self.d.len()
    }

    /// D in factor order.
    pub fn d(&self) -> &[f64] {
        &self.d
    }

    /// Inertia of A (Sylvester: that of D). For A = K - sigma M the number of negative pivots
    /// is the number of eigenvalues below sigma (Sturm count).
    pub fn inertia(&self) -> Inertia {
        let mut i = Inertia::default();
        for &d in &self.d {
            if d < 0.0 {
                i.negative += 1;
            } else if d > 0.0 {
                i.positive += 1;
            } else {
                i.zero += 1;
            }
        }
        i
    }

    /// Pivots with the (unpermuted) equation each belongs to, in factor order.
    pub fn pivots_by_equation(&self) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.d
            .iter()
            .enumerate()
            .map(|(k, d)| (self.symbolic.original_index(k), *d))
    }

    /// The (unpermuted) equation of the first negative pivot in factor order, if any.
    pub fn first_negative_equation(&self) -> Option<usize> {
        self.pivots_by_equation()
            .find(|(_, d)| *d < 0.0)
            .map(|(e, _)| e)
    }

    /// Smallest |D| relative to the largest (a conditioning indicator).
    pub fn min_pivot_ratio(&self) -> f64 {
        let max = self.d.iter().fold(0.0f64, |a, d| a.max(d.abs()));
        let min = self.d.iter().fold(f64::INFINITY, |a, d| a.min(d.abs()));
        if max > 0.0 {
            min / max
        } else {
            0.0
        }
    }

    /// Solve A X = B in place for a block of right-hand sides.
    pub fn solve_in_place(&self, b: &mut Mat<f64>) {
        let p = par_for(self.n());
        let ldlt =
            faer::sparse::linalg::cholesky::LdltRef::new(&self.symbolic.inner, &self.l_values);
        let mut mem = MemBuffer::new(
            self.symbolic
                .inner
                .solve_in_place_scratch::<f64>(b.ncols(), p),
        );
        ldlt.solve_in_place_with_conj(faer::Conj::No, b.as_mut(), p, MemStack::new(&mut mem));
    }

    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let mut m = Mat::<f64>::from_fn(b.len(), 1, |i, _| b[i]);
        self.solve_in_place(&mut m);
        (0..b.len()).map(|i| m[(i, 0)]).collect()
    }
}
