//! Shift-invert block Lanczos for K x = lambda M x (K, M symmetric, K positive semi-definite,
//! M positive semi-definite), with Sturm-sequence proof that no eigenvalue in the requested
//! window was missed.
//!
//! * Operator: Op = (K - sigma M)^-1 M, self-adjoint in the M inner product; its eigenvalues
//!   theta = 1 / (lambda - sigma) are largest next to the shift. One L D L^T of K - sigma M
//!   (no pivoting, [`LdltFactor`]) gives both the operator and the inertia (the number of
//!   negative pivots = number of eigenvalues below sigma).
//! * Block Lanczos with blocks of `block` vectors (multi-RHS solves cost little more than one;
//!   blocks find multiplicities up to the block size directly), full M-reorthogonalisation
//!   (classical Gram-Schmidt, twice) against all Lanczos vectors and against locked
//!   (already accepted) eigenvectors. Dependent columns are dropped, so a Krylov space that
//!   becomes invariant (tiny models) simply ends the run with exact Ritz pairs.
//! * The starting block is Op applied to a pseudo-random block: it has no component in the
//!   null space of M (massless DOFs), which keeps the M semi-inner product definite on the
//!   Krylov space (Ericsson-Ruhe purification).
//! * Convergence: the Ritz pair (theta, y = V s) has ||Op y - theta y||_M = ||B s_last||; it is
//!   accepted when that is <= tol |theta|.
//! * Outer loop: accepted pairs are locked; the run repeats at new shifts until the Sturm counts
//!   prove completeness: for a range [lo, hi] found = n(hi) - n(lo); for the lowest ND,
//!   n(mu) - n(lo) = found below mu for a point mu just above the ND-th eigenvalue.
//! * With sequential kernels, the Sturm check point for the lowest ND is fixed as soon as the
//!   first run's lowest ND Ritz values are accurate (between the ND-th and the next one); with
//!   two or more threads its factorization starts on a second thread and overlaps the
//!   remaining iterations, with one it runs when the check is due. The proof at the end is
//!   unchanged, and the ordinary check runs if it does not hold.
//! * Thread count: every reduction has a fixed order (the kernels are sequential below
//!   `factor::PAR_MIN_ORDER`; [`SymCsc::mul_block`] computes each column with the same
//!   operations whatever the grouping), so with the assembly's fixed chunks the results are
//!   bit-identical on any rayon pool below that order (tests/determinism.rs).
//! * Free-free models: K is singular, so the default shift is slightly negative (a tiny
//!   fraction of the largest diagonal ratio K_ii / M_ii) when K alone cannot be factored
//!   safely; rigid-body modes then come out as the eigenvalues next to the shift.

use super::factor::{par_for, FactorError, LdltFactor, SymbolicFactor};
use crate::assembly::Pattern;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use rayon::prelude::*;

/// A symmetric matrix stored as its lower triangle on a [`Pattern`].
#[derive(Clone, Copy, Debug)]
pub struct SymCsc<'a> {
    pub pattern: &'a Pattern,
    pub values: &'a [f64],
}

impl SymCsc<'_> {
    pub fn n(&self) -> usize {
        self.pattern.n()
    }

    /// y = A x for one vector.
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        let (cp, ri, v) = (self.pattern.col_ptr(), self.pattern.row_idx(), self.values);
        y.iter_mut().for_each(|y| *y = 0.0);
        for j in 0..self.n() {
            let xj = x[j];
            let mut acc = 0.0;
            for p in cp[j]..cp[j + 1] {
                let i = ri[p];
                let a = v[p];
                if i == j {
                    acc += a * xj;
                } else {
                    y[i] += a * xj;
                    acc += a * x[i];
                }
            }
            y[j] += acc;
        }
    }

    /// Y = A X for a column-major block (n x cols, cols = x.len() / n).
    ///
    /// One pass over the matrix serves up to [`MUL_GROUP`] columns (interleaved row-major
    /// copies of X and Y), so each stored entry is read once per group instead of once per
    /// column: the product is bound by the matrix traffic, not by the flops. Groups run in
    /// parallel on the rayon pool.
    pub fn mul_block(&self, x: &[f64], y: &mut [f64]) {
        let n = self.n();
        if n == 0 {
            return;
        }
        let cols = x.len() / n;
        if cols <= 1 {
            if cols == 1 {
                self.mul_vec(&x[..n], &mut y[..n]);
            }
            return;
        }
        // Split into at most MUL_GROUP-wide groups, at least one per thread when there
        // are several. The split does not change the arithmetic: each column's sums run in
        // the same order in mul_vec and every mul_fixed width.
        let threads = if n >= super::factor::PAR_MIN_ORDER {
            rayon::current_num_threads().max(1)
        } else {
            1
        };
        let per = cols.div_ceil(threads).clamp(1, MUL_GROUP);
        let per = if threads > 1 && cols >= 2 * threads {
            per
        } else {
            cols.min(MUL_GROUP)
        };
        if threads == 1 {
            for (yc, xc) in y[..n * cols]
                .chunks_mut(n * per)
                .zip(x[..n * cols].chunks(n * per))
            {
                self.mul_group(xc, yc);
            }
            return;
        }
        y[..n * cols]
            .par_chunks_mut(n * per)
            .zip(x[..n * cols].par_chunks(n * per))
            .for_each(|(yc, xc)| self.mul_group(xc, yc));
    }

    /// Y = A X for a group of columns (column-major in and out), one pass over A.
    fn mul_group(&self, x: &[f64], y: &mut [f64]) {
        let n = self.n();
        match x.len() / n {
            0 => {}
            1 => self.mul_vec(x, y),
            2 => self.mul_fixed::<2>(x, y),
            3 => self.mul_fixed::<3>(x, y),
            4 => self.mul_fixed::<4>(x, y),
            5 => self.mul_fixed::<5>(x, y),
            6 => self.mul_fixed::<6>(x, y),
            7 => self.mul_fixed::<7>(x, y),
            8 => self.mul_fixed::<8>(x, y),
            b => {
                // Wider groups in chunks of 8 (and the rest).
                let mut c = 0;
                while c < b {
                    let w = (b - c).min(8);
                    let (xs, ys) = (&x[c * n..(c + w) * n], &mut y[c * n..(c + w) * n]);
                    self.mul_group(xs, ys);
                    c += w;
                }
            }
        }
    }

    /// Y = A X for exactly `B` columns: interleaved row-major copies so the B values of a
    /// row are contiguous (fixed-width inner loops the compiler vectorises).
    fn mul_fixed<const B: usize>(&self, x: &[f64], y: &mut [f64]) {
        let n = self.n();
        let (cp, ri, v) = (self.pattern.col_ptr(), self.pattern.row_idx(), self.values);
        let mut xr = vec![[0.0f64; B]; n];
        for c in 0..B {
            for (i, xv) in x[c * n..(c + 1) * n].iter().enumerate() {
                xr[i][c] = *xv;
            }
        }
        let mut yr = vec![[0.0f64; B]; n];
        for j in 0..n {
            let (s, e) = (cp[j], cp[j + 1]);
            let xj = xr[j];
            let mut acc = [0.0f64; B];
            // Rows are sorted and the diagonal, when stored, comes first: the off-diagonal
            // loop has no branch (the product is ~10 % of a small modal run).
            let first = if s < e && ri[s] == j {
                let d = v[s];
                for c in 0..B {
                    acc[c] = d * xj[c];
                }
                s + 1
            } else {
                s
            };
            for (&i, &a) in ri[first..e].iter().zip(&v[first..e]) {
                let xi = xr[i];
                let yi = &mut yr[i];
                for c in 0..B {
                    acc[c] += a * xi[c];
                    yi[c] += a * xj[c];
                }
            }
            let yj = &mut yr[j];
            for c in 0..B {
                yj[c] += acc[c];
            }
        }
        for c in 0..B {
            for (i, yv) in y[c * n..(c + 1) * n].iter_mut().enumerate() {
                *yv = yr[i][c];
            }
        }
    }

    /// Diagonal entries.
    pub fn diagonal(&self) -> Vec<f64> {
        (0..self.n())
            .map(|j| self.values[self.pattern.diag_position(j)])
            .collect()
    }
}

/// Widest column group of one pass of [`SymCsc::mul_block`].
const MUL_GROUP: usize = 8;

/// Parameters of the eigensolver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LanczosParams {
    /// Block size (vectors per Lanczos step).
    pub block: usize,
    /// Convergence tolerance on ||Op y - theta y||_M / |theta|.
    pub tol: f64,
    /// Maximum number of shifts (factorizations used as operators).
    pub max_shifts: usize,
    /// Seed of the start blocks.
    pub seed: u64,
}

impl Default for LanczosParams {
    fn default() -> Self {
        LanczosParams {
            block: 6,
            tol: 1e-10,
            max_shifts: 12,
            seed: 0x9E37_79B9_7F4A_7C15,
        }
    }
}

/// Which eigenvalues (lambda = omega^2) are wanted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    /// Lower bound (None: all, including rigid-body modes).
    pub lo: Option<f64>,
    /// Upper bound (None: no bound; then `count` must be given).
    pub hi: Option<f64>,
    /// At most this many, the lowest in [lo, hi].
    pub count: Option<usize>,
}

/// Sturm-sequence check of a solution: `count` eigenvalues lie in [lo, upper) by the inertia of
/// K - sigma M at both ends, and the solver found `found` there.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SturmCheck {
    pub lower: Option<f64>,
    pub upper: f64,
    pub count: usize,
    pub found: usize,
}

impl SturmCheck {
    pub fn passed(&self) -> bool {
        self.count == self.found
    }
}

/// Work counters.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct EigenStats {
    /// Numeric factorizations (operators and Sturm counts).
    pub factorizations: usize,
    /// Shifts used as operators.
    pub shifts: usize,
    /// Block solves and the vectors they solved for.
    pub block_solves: usize,
    pub solved_vectors: usize,
    /// Lanczos steps (blocks) over all runs.
    pub steps: usize,
    /// Seconds in numeric factorizations and in the Lanczos iterations.
    pub factor_s: f64,
    pub iterate_s: f64,
    /// Parts of `iterate_s` [s]: block solves with the operator factor; M-orthogonalisation
    /// (Gram-Schmidt GEMMs and the M products); projected problems (eigen-decompositions of
    /// T, Ritz vectors). `refine_s`: the final subspace-iteration refinement (its solve
    /// included; not part of `iterate_s` or `solve_s`).
    pub solve_s: f64,
    pub orthogonalize_s: f64,
    pub projected_s: f64,
    pub refine_s: f64,
    /// Seconds in the factorizations that only count eigenvalues (Sturm checks), part of
    /// `factor_s`.
    pub sturm_factor_s: f64,
}

/// Eigenpairs sorted by eigenvalue, M-orthonormal vectors (columns, order n).
#[derive(Clone, Debug)]
pub struct EigenSolution {
    pub values: Vec<f64>,
    pub vectors: Mat<f64>,
    pub sturm: SturmCheck,
    pub stats: EigenStats,
    /// The operator shifts used.
    pub shifts: Vec<f64>,
    /// Free-set equations held at zero as massless mechanisms ([`massless_mechanisms`]).
    pub mechanisms: Vec<usize>,
}

#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EigenError {
    #[error("the mass matrix is zero: no eigenvalues")]
    NoMass,
    #[error("no upper frequency and no number of roots: nothing to compute")]
    Unbounded,
    #[error("factorization of K - sigma M failed at sigma = {sigma:e}: {error}")]
    Factor { sigma: f64, error: FactorError },
    /// `equation`: the free-set equation of the first negative pivot.
    #[error("K has {count} negative eigenvalue(s) below the lowest shift (unstable structure)")]
    Negative {
        count: usize,
        equation: Option<usize>,
    },
    #[error("Sturm check failed after {shifts} shifts: {count} eigenvalues in the window, {found} found")]
    Incomplete {
        shifts: usize,
        count: usize,
        found: usize,
    },
}

/// Simple xorshift for reproducible start blocks.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        let mut x = self.0;
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        self.0 = x;
        (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    }
}

fn view(data: &[f64], n: usize, cols: usize) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(&data[..n * cols], n, cols)
}

fn view_mut(data: &mut [f64], n: usize, cols: usize) -> MatMut<'_, f64> {
    MatMut::from_column_major_slice_mut(&mut data[..n * cols], n, cols)
}

/// Basis with its M-image, column-major.
struct Basis {
    n: usize,
    cols: usize,
    x: Vec<f64>,
    mx: Vec<f64>,
}

impl Basis {
    fn new(n: usize) -> Self {
        Self::with_capacity(n, 0)
    }
    /// Room for `cols` vectors up front: growing by doubling copied the whole basis (and
    /// touched fresh pages) several times per run.
    fn with_capacity(n: usize, cols: usize) -> Self {
        Basis {
            n,
            cols: 0,
            x: Vec::with_capacity(n * cols),
            mx: Vec::with_capacity(n * cols),
        }
    }
    fn push(&mut self, x: &[f64], mx: &[f64]) {
        self.x.extend_from_slice(x);
        self.mx.extend_from_slice(mx);
        self.cols += 1;
    }
    fn col(&self, j: usize) -> &[f64] {
        &self.x[j * self.n..(j + 1) * self.n]
    }
    /// W -= X (MX^T W), returns the coefficients (cols x w).
    fn project_out(&self, w: &mut [f64], wc: usize) -> Mat<f64> {
        self.project_out_from(0, w, wc)
    }
    /// As [`Self::project_out`] against columns `from..` only (coefficients (cols - from) x w).
    fn project_out_from(&self, from: usize, w: &mut [f64], wc: usize) -> Mat<f64> {
        let n = self.n;
        let k = self.cols.saturating_sub(from);
        let mut h = Mat::<f64>::zeros(k, wc);
        if k == 0 || wc == 0 {
            return h;
        }
        let p = par_for(n);
        matmul(
            h.as_mut(),
            Accum::Replace,
            view(&self.mx[from * n..], n, k).transpose(),
            view(w, n, wc),
            1.0,
            p,
        );
        matmul(
            view_mut(w, n, wc),
            Accum::Add,
            view(&self.x[from * n..], n, k),
            h.as_ref(),
            -1.0,
            p,
        );
        h
    }
    /// M W -= MX H after W -= X H (keeps M W current without a sparse product).
    fn update_m(&self, mw: &mut [f64], wc: usize, h: &Mat<f64>) {
        let n = self.n;
        if self.cols == 0 || wc == 0 {
            return;
        }
        matmul(
            view_mut(mw, n, wc),
            Accum::Add,
            view(&self.mx, n, self.cols),
            h.as_ref(),
            -1.0,
            par_for(n),
        );
    }
}

/// Eigen-decomposition (ascending values, vectors in columns) of a small symmetric matrix
/// (lower triangle read), always sequential: the projected problems are at most a few
/// hundred wide, and faer's global rayon parallelism made them 10x slower on the loaded
/// 2-core machine (20^3 cube: 0.39 s instead of 0.05 s).
fn sym_eig(a: &Mat<f64>) -> Option<(Vec<f64>, Mat<f64>)> {
    use faer::linalg::evd::{self_adjoint_evd, self_adjoint_evd_scratch, ComputeEigenvectors};
    let n = a.nrows();
    let mut s = faer::Col::<f64>::zeros(n);
    let mut u = Mat::<f64>::zeros(n, n);
    let mut mem = MemBuffer::new(self_adjoint_evd_scratch::<f64>(
        n,
        ComputeEigenvectors::Yes,
        Par::Seq,
        Default::default(),
    ));
    self_adjoint_evd(
        a.as_ref(),
        s.as_diagonal_mut(),
        Some(u.as_mut()),
        Par::Seq,
        MemStack::new(&mut mem),
        Default::default(),
    )
    .ok()?;
    Some(((0..n).map(|i| s[i]).collect(), u))
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// One operator: the L D L^T of K - sigma M.
struct Operator<'a> {
    fac: LdltFactor,
    m: SymCsc<'a>,
    sigma: f64,
}

impl Operator<'_> {
    /// W = (K - sigma M)^-1 (M X) given M X.
    fn apply_to_mx(&self, mx: &[f64], cols: usize, stats: &mut EigenStats) -> Vec<f64> {
        let n = self.m.n();
        let t0 = std::time::Instant::now();
        let mut w = vec![0.0; n * cols];
        let mut b = Mat::<f64>::from_fn(n, cols, |i, j| mx[j * n + i]);
        self.fac.solve_in_place(&mut b);
        for j in 0..cols {
            for i in 0..n {
                w[j * n + i] = b[(i, j)];
            }
        }
        stats.solve_s += t0.elapsed().as_secs_f64();
        stats.block_solves += 1;
        stats.solved_vectors += cols;
        w
    }
}

/// What one Lanczos run should collect.
struct RunGoal {
    lo: f64,
    hi: f64,
    /// Wanted new eigenvalues in [lo, hi] (lowest first).
    need: usize,
    max_dim: usize,
}

struct RunResult {
    /// Converged pairs in [lo, hi]: (lambda, vector, M vector).
    pairs: Vec<(f64, Vec<f64>, Vec<f64>)>,
    /// Smallest eigenvalue estimate >= lo that did not converge (or converged outside).
    next: Option<f64>,
}

/// M-orthonormalise the columns of `w` against `locked`, the Lanczos basis `v` and each
/// other. Returns the kept columns, their M-images, the coefficient matrix R (kept x cols)
/// with w_in = V_new R + (components along v, locked) (only the in-block part) and the
/// coefficients along `v`.
///
/// One sparse product per call: M w is formed after the projections (classical Gram-Schmidt,
/// BLAS-3), and the M-norm of the input, which the drop test needs, follows from the
/// coefficients (X is M-orthonormal: ||w_in||_M^2 = ||h||^2 + ||w_out||_M^2).
///
/// Full reorthogonalisation at the cost of about one pass over the basis: the columns
/// `local_from..` of `v` (the last two Lanczos blocks, where W = Op V_j has its large
/// components) are projected out first, then one pass over `locked` and all of `v` removes what
/// round-off left, and a second pass runs only if that pass cancelled more than 1 - 1/sqrt(2)
/// of a column's M-norm (the Daniel-Gragg-Kaufman-Stewart criterion, "twice is enough").
/// Two unconditional full passes cost 0.109 s of 0.63 s on the 15^3 cube.
fn orthonormalize(
    w: &mut [f64],
    cols: usize,
    m: &SymCsc,
    locked: &Basis,
    v: &Basis,
    local_from: usize,
) -> (Vec<f64>, Vec<f64>, Mat<f64>, Mat<f64>) {
    let n = m.n();
    let mut h_total = Mat::<f64>::zeros(v.cols, cols);
    let mut h_locked = Mat::<f64>::zeros(locked.cols, cols);
    let local_from = local_from.min(v.cols);
    let h0 = v.project_out_from(local_from, w, cols);
    for j in 0..cols {
        for i in local_from..v.cols {
            h_total[(i, j)] += h0[(i - local_from, j)];
        }
    }
    // Accumulates a full pass' coefficients; returns each column's squared coefficient norm
    // (its squared M-norm before the pass = that + what is left).
    let add = |h_total: &mut Mat<f64>, h_locked: &mut Mat<f64>, h: &Mat<f64>, hl: &Mat<f64>| {
        (0..cols)
            .map(|j| {
                let mut c2 = 0.0;
                for i in 0..v.cols {
                    h_total[(i, j)] += h[(i, j)];
                    c2 += h[(i, j)].powi(2);
                }
                for i in 0..locked.cols {
                    h_locked[(i, j)] += hl[(i, j)];
                    c2 += hl[(i, j)].powi(2);
                }
                c2
            })
            .collect::<Vec<f64>>()
    };
    let hl = locked.project_out(w, cols);
    let h = v.project_out(w, cols);
    let pass_coef2 = add(&mut h_total, &mut h_locked, &h, &hl);
    let mut mw = vec![0.0; n * cols];
    m.mul_block(w, &mut mw);
    let cancelled = (0..cols).any(|c| {
        let left = dot(&w[c * n..(c + 1) * n], &mw[c * n..(c + 1) * n]).max(0.0);
        // ||w_after||^2 < ||w_before||^2 / 2
        left < 0.5 * (left + pass_coef2[c])
    });
    if cancelled {
        let hl = locked.project_out(w, cols);
        let h = v.project_out(w, cols);
        locked.update_m(&mut mw, cols, &hl);
        v.update_m(&mut mw, cols, &h);
        add(&mut h_total, &mut h_locked, &h, &hl);
    }
    let base_norms: Vec<f64> = (0..cols)
        .map(|c| {
            let hv: f64 = (0..v.cols).map(|i| h_total[(i, c)].powi(2)).sum();
            let hl: f64 = (0..locked.cols).map(|i| h_locked[(i, c)].powi(2)).sum();
            let wn = dot(&w[c * n..(c + 1) * n], &mw[c * n..(c + 1) * n]).max(0.0);
            (hv + hl + wn).sqrt()
        })
        .collect();
    let mut kept: Vec<f64> = Vec::new();
    let mut kept_m: Vec<f64> = Vec::new();
    let mut r = Mat::<f64>::zeros(cols, cols);
    let mut k = 0usize;
    for c in 0..cols {
        let (wc, mwc) = (&mut w[c * n..(c + 1) * n], &mut mw[c * n..(c + 1) * n]);
        let mut coef = vec![0.0; k];
        for _ in 0..2 {
            for q in 0..k {
                let (vq, mvq) = (&kept[q * n..(q + 1) * n], &kept_m[q * n..(q + 1) * n]);
                let h = dot(mvq, wc);
                coef[q] += h;
                wc.iter_mut().zip(vq).for_each(|(a, b)| *a -= h * b);
                mwc.iter_mut().zip(mvq).for_each(|(a, b)| *a -= h * b);
            }
        }
        // The in-block coefficients belong to R even when the column is dropped (it is then
        // a combination of the kept ones).
        for (q, cq) in coef.iter().enumerate() {
            r[(q, c)] = *cq;
        }
        let nrm2 = dot(wc, mwc);
        if nrm2.is_nan() || nrm2 <= 0.0 || nrm2.sqrt() <= 1e-10 * base_norms[c] {
            continue;
        }
        let nrm = nrm2.sqrt();
        r[(k, c)] = nrm;
        wc.iter_mut().for_each(|a| *a /= nrm);
        mwc.iter_mut().for_each(|a| *a /= nrm);
        kept.extend_from_slice(wc);
        kept_m.extend_from_slice(mwc);
        k += 1;
    }
    let r = Mat::<f64>::from_fn(k, cols, |i, j| r[(i, j)]);
    (kept, kept_m, r, h_total)
}

/// Called after every Lanczos step with the candidates (lambda, relative residual estimate).
type Probe<'a> = dyn FnMut(&[(f64, f64)]) + 'a;

/// One block Lanczos run at the operator's shift, deflated against `locked`.
fn run(
    op: &Operator,
    locked: &Basis,
    goal: &RunGoal,
    params: &LanczosParams,
    rng: &mut Rng,
    stats: &mut EigenStats,
    probe: &mut Probe,
) -> RunResult {
    let n = op.m.n();
    let b = params
        .block
        .max(1)
        .min(n.saturating_sub(locked.cols).max(1));
    // Start: Op applied to a random block (purified).
    let r: Vec<f64> = (0..n * b).map(|_| rng.next()).collect();
    let mut mr = vec![0.0; n * b];
    op.m.mul_block(&r, &mut mr);
    let mut w = op.apply_to_mx(&mr, b, stats);
    let v = Basis::with_capacity(n, goal.max_dim + b);
    let t0 = std::time::Instant::now();
    let (x0, mx0, _, _) = orthonormalize(&mut w, b, &op.m, locked, &v, 0);
    stats.orthogonalize_s += t0.elapsed().as_secs_f64();
    let mut v = v;
    let mut widths: Vec<usize> = Vec::new();
    let w0 = x0.len() / n.max(1);
    for c in 0..w0 {
        v.push(&x0[c * n..(c + 1) * n], &mx0[c * n..(c + 1) * n]);
    }
    widths.push(w0);
    // T blocks: a[j] (w_j x w_j), bsub[j] (w_{j+1} x w_j).
    let mut t_diag: Vec<Mat<f64>> = Vec::new();
    let mut t_sub: Vec<Mat<f64>> = Vec::new();
    let mut result = RunResult {
        pairs: Vec::new(),
        next: None,
    };
    if w0 == 0 {
        return result;
    }
    let mut start = 0usize;
    // Convergence checks (an EVD of the whole projected matrix each) are skipped while the
    // observed per-step decay of the worst wanted residual estimate predicts no event yet
    // (speculative Sturm threshold, convergence): (step, worst estimate) of the last check.
    let mut last_check: Option<(usize, f64)> = None;
    let mut skip_until = 0usize;
    let mut step = 0usize;
    loop {
        step += 1;
        let wj = widths[widths.len() - 1];
        // W = Op V_j.
        let mvj = &v.mx[start * n..(start + wj) * n];
        let mut w = op.apply_to_mx(mvj, wj, stats);
        stats.steps += 1;
        let t0 = std::time::Instant::now();
        // Local recurrence blocks: V_{j-1} and V_j.
        let local_from = start
            - if widths.len() >= 2 {
                widths[widths.len() - 2]
            } else {
                0
            };
        let (xn, mxn, bnext, h) = orthonormalize(&mut w, wj, &op.m, locked, &v, local_from);
        stats.orthogonalize_s += t0.elapsed().as_secs_f64();
        let t_proj = std::time::Instant::now();
        // A_j from the projection on V_j (symmetrised).
        let aj = Mat::<f64>::from_fn(wj, wj, |i, k| 0.5 * (h[(start + i, k)] + h[(start + k, i)]));
        t_diag.push(aj);
        let wn = bnext.nrows();
        let m_dim = start + wj;
        let exhausted = wn == 0;
        let at_cap = m_dim + wn > goal.max_dim || m_dim + wn > n.saturating_sub(locked.cols);
        // Convergence check, unless skipped (a skipped step only extends the basis).
        if step >= skip_until || exhausted || at_cap {
            // Ritz values of T (m_dim x m_dim).
            let mut t = Mat::<f64>::zeros(m_dim, m_dim);
            let mut off = 0usize;
            for (j, a) in t_diag.iter().enumerate() {
                let w = widths[j];
                for r in 0..w {
                    for c in 0..w {
                        t[(off + r, off + c)] = a[(r, c)];
                    }
                }
                if j + 1 < t_diag.len() {
                    let bs: &Mat<f64> = &t_sub[j];
                    for r in 0..bs.nrows() {
                        for c in 0..w {
                            t[(off + w + r, off + c)] = bs[(r, c)];
                            t[(off + c, off + w + r)] = bs[(r, c)];
                        }
                    }
                }
                off += w;
            }
            let Some((theta, s)) = sym_eig(&t) else {
                return result;
            };
            // Residual estimates ||B_{j+1} s_last||.
            let est: Vec<f64> = (0..m_dim)
                .map(|i| {
                    let mut acc = 0.0;
                    for r in 0..wn {
                        let mut x = 0.0;
                        for c in 0..wj {
                            x += bnext[(r, c)] * s[(start + c, i)];
                        }
                        acc += x * x;
                    }
                    acc.sqrt()
                })
                .collect();
            // Candidates: lambda in [lo, hi], ascending.
            let mut cand: Vec<(f64, usize, bool)> = (0..m_dim)
                .filter(|&i| theta[i] != 0.0)
                .map(|i| {
                    let lam = op.sigma + 1.0 / theta[i];
                    (lam, i, est[i] <= params.tol * theta[i].abs())
                })
                .filter(|c| c.0 >= goal.lo && c.0 <= goal.hi)
                .collect();
            cand.sort_by(|a, b| a.0.total_cmp(&b.0));
            // (lambda, relative residual estimate) of every candidate, for the speculative
            // Sturm check.
            let list: Vec<(f64, f64)> = cand
                .iter()
                .map(|c| (c.0, est[c.1] / theta[c.1].abs()))
                .collect();
            probe(&list);
            let first_unconv = cand.iter().position(|c| !c.2).unwrap_or(cand.len());
            let done = (first_unconv >= goal.need && cand.len() >= goal.need && goal.need > 0)
                || exhausted
                || at_cap;
            if done {
                let sel: Vec<usize> = cand.iter().filter(|c| c.2).map(|c| c.1).collect();
                if !sel.is_empty() {
                    let mut y = Mat::<f64>::zeros(n, sel.len());
                    let ssel = Mat::<f64>::from_fn(m_dim, sel.len(), |r, c| s[(r, sel[c])]);
                    matmul(
                        y.as_mut(),
                        Accum::Replace,
                        view(&v.x, n, m_dim),
                        ssel.as_ref(),
                        1.0,
                        par_for(n),
                    );
                    // M y = (M V) s: no sparse product needed.
                    let mut my = Mat::<f64>::zeros(n, sel.len());
                    matmul(
                        my.as_mut(),
                        Accum::Replace,
                        view(&v.mx, n, m_dim),
                        ssel.as_ref(),
                        1.0,
                        par_for(n),
                    );
                    for (c, &i) in sel.iter().enumerate() {
                        let lam = op.sigma + 1.0 / theta[i];
                        result.pairs.push((
                            lam,
                            y.col(c).iter().copied().collect(),
                            my.col(c).iter().copied().collect(),
                        ));
                    }
                }
                result.next = cand.iter().find(|c| !c.2).map(|c| c.0);
                stats.projected_s += t_proj.elapsed().as_secs_f64();
                return result;
            }
            // Predict the steps to the next event from the decay since the last check; check
            // one step before it (at most 3 skipped steps, none if the decay is slow or unknown).
            if goal.need > 0 && list.len() >= goal.need {
                let worst = list[..goal.need].iter().map(|c| c.1).fold(0.0f64, |a, e| {
                    if e.is_nan() {
                        f64::INFINITY
                    } else {
                        a.max(e)
                    }
                });
                let thr = if worst > SPECULATE_EST {
                    SPECULATE_EST
                } else {
                    params.tol
                };
                if let Some((s0, w0)) = last_check {
                    let rate = (worst / w0).powf(1.0 / (step - s0) as f64);
                    if worst.is_finite() && rate > 0.0 && rate < 0.9 && worst > thr {
                        let k = ((thr / worst).ln() / rate.ln()).floor() as usize;
                        skip_until = step + k.saturating_sub(1).min(3) + 1;
                    }
                }
                last_check = Some((step, worst));
            }
        }
        stats.projected_s += t_proj.elapsed().as_secs_f64();
        t_sub.push(bnext);
        for c in 0..wn {
            v.push(&xn[c * n..(c + 1) * n], &mxn[c * n..(c + 1) * n]);
        }
        widths.push(wn);
        start = m_dim;
    }
}

/// Sturm count: eigenvalues below `sigma` and the factor (reusable as operator).
fn factor_at(
    symbolic: &SymbolicFactor,
    k: &SymCsc,
    m: &SymCsc,
    sigma: f64,
    stats: &mut EigenStats,
) -> Result<LdltFactor, EigenError> {
    let t0 = std::time::Instant::now();
    let vals: Vec<f64> = k
        .values
        .iter()
        .zip(m.values)
        .map(|(a, b)| a - sigma * b)
        .collect();
    let r = symbolic.factor_ldlt(&vals);
    stats.factorizations += 1;
    stats.factor_s += t0.elapsed().as_secs_f64();
    r.map_err(|error| EigenError::Factor { sigma, error })
}

/// Factor at sigma, nudging it by a relative 1e-6 (up to 3 times) if a pivot is exactly zero.
fn factor_near(
    symbolic: &SymbolicFactor,
    k: &SymCsc,
    m: &SymCsc,
    sigma: f64,
    scale: f64,
    stats: &mut EigenStats,
) -> Result<(f64, LdltFactor), EigenError> {
    let mut s = sigma;
    let mut last = None;
    for _ in 0..4 {
        match factor_at(symbolic, k, m, s, stats) {
            Ok(f) => return Ok((s, f)),
            Err(e) => {
                last = Some(e);
                s -= 1e-6 * s.abs().max(1e-6 * scale);
            }
        }
    }
    Err(last.unwrap_or(EigenError::NoMass))
}

/// [`massless_mechanisms`]' result: K's values with the mechanisms held (None: none found),
/// the equations held, and the factor at the shift.
type Held = (Option<Vec<f64>>, Vec<usize>, LdltFactor);

/// Relative size |D_j| / |A_jj| below which a pivot on a massless equation is round-off.
const MECHANISM_PIVOT: f64 = 1e-11;

/// Massless mechanisms: directions x with K x = 0 and M x = 0 (e.g. the rotation of a line of
/// lumped-mass CBARs about its own axis: no torsional inertia, no stiffness). K - sigma M is
/// then singular at every sigma, its pivot there is round-off of either sign (a false
/// "negative eigenvalue") and the solves blow up along x. Each such direction ends in a
/// round-off pivot on a massless equation (M_jj = 0; x lies on massless DOFs); holding that
/// equation at zero (its off-diagonal K entries dropped) leaves every other eigenpair as it
/// is, since x can be added to any eigenvector to zero its component j. Returns the fixed
/// K values (None if there is no mechanism), the equations held and the factor at `sigma`.
fn massless_mechanisms(
    symbolic: &SymbolicFactor,
    k: &SymCsc,
    m: &SymCsc,
    sigma: f64,
    first: LdltFactor,
    stats: &mut EigenStats,
) -> Result<Held, EigenError> {
    let md = m.diagonal();
    if md.iter().all(|v| *v > 0.0) {
        return Ok((None, Vec::new(), first));
    }
    let (pattern, kd) = (k.pattern, k.diagonal());
    // K's scale, for a held equation whose diagonal is zero (it would stay singular).
    let k_scale = kd.iter().fold(0.0f64, |a, x| a.max(x.abs())).max(1.0);
    let mut is_held = vec![false; pattern.n()];
    let mut held: Vec<usize> = Vec::new();
    let mut vals: Option<Vec<f64>> = None;
    let mut f = first;
    // Each pass holds every round-off pivot found; a mechanism hidden behind another shows
    // after the refactorization (at most a few passes in practice).
    for _ in 0..8 {
        // On a massless equation K - sigma M is K: its pivot is round-off against K_jj.
        let new: Vec<usize> = f
            .pivots_by_equation()
            .filter(|&(j, d)| {
                md[j] == 0.0 && !is_held[j] && d.abs() <= MECHANISM_PIVOT * kd[j].abs()
            })
            .map(|(j, _)| j)
            .collect();
        if new.is_empty() {
            break;
        }
        for &j in &new {
            is_held[j] = true;
        }
        held.extend(&new);
        let v = vals.get_or_insert_with(|| k.values.to_vec());
        let (cp, ri) = (pattern.col_ptr(), pattern.row_idx());
        for c in 0..pattern.n() {
            for p in cp[c]..cp[c + 1] {
                let r = ri[p];
                if r != c && (is_held[r] || is_held[c]) {
                    v[p] = 0.0;
                }
            }
        }
        for &j in &new {
            let pd = pattern.diag_position(j);
            if v[pd] <= 0.0 {
                v[pd] = k_scale;
            }
        }
        let kf = SymCsc { pattern, values: v };
        f = factor_at(symbolic, &kf, m, sigma, stats)?;
    }
    held.sort_unstable();
    Ok((vals, held, f))
}

/// Solve K x = lambda M x for the eigenvalues in `window`.
pub fn solve(
    symbolic: &SymbolicFactor,
    k: SymCsc,
    m: SymCsc,
    window: Window,
    params: &LanczosParams,
) -> Result<EigenSolution, EigenError> {
    let n = k.n();
    let mut stats = EigenStats::default();
    let kd = k.diagonal();
    let md = m.diagonal();
    let scale = kd
        .iter()
        .zip(&md)
        .filter(|(_, m)| **m > 0.0)
        .map(|(k, m)| k / m)
        .fold(0.0f64, f64::max);
    if md.iter().all(|m| *m <= 0.0) || scale.is_nan() || scale <= 0.0 {
        return Err(EigenError::NoMass);
    }
    if window.hi.is_none() && window.count.is_none() {
        return Err(EigenError::Unbounded);
    }
    let mut rng = Rng(params.seed | 1);
    let lo = window.lo.unwrap_or(f64::NEG_INFINITY);
    let hi = window.hi.unwrap_or(f64::INFINITY);
    // Lower end: Sturm count there, and the first operator (after holding massless
    // mechanisms, which make every K - sigma M singular).
    let mut held_values: Option<Vec<f64>> = None;
    let mut mechanisms = Vec::new();
    let (mut sigma, first, n_lo) = if let Some(l) = window.lo {
        let (s, f) = factor_near(symbolic, &k, &m, l, scale, &mut stats)?;
        let (v, held, f) = massless_mechanisms(symbolic, &k, &m, s, f, &mut stats)?;
        (held_values, mechanisms) = (v, held);
        let c = f.inertia().negative;
        (s, f, c)
    } else {
        // K itself if it is safely positive definite; else a small negative shift (rigid
        // body modes or mechanisms make K singular).
        let f0 = factor_at(symbolic, &k, &m, 0.0, &mut stats).ok();
        match f0 {
            Some(f) if f.inertia().negative == 0 && f.min_pivot_ratio() > 1e-9 => (0.0, f, 0),
            _ => {
                let (s, f) = factor_near(symbolic, &k, &m, -1e-8 * scale, scale, &mut stats)?;
                let (v, held, f) = massless_mechanisms(symbolic, &k, &m, s, f, &mut stats)?;
                (held_values, mechanisms) = (v, held);
                let neg = f.inertia().negative;
                if neg > 0 {
                    return Err(EigenError::Negative {
                        count: neg,
                        equation: f.first_negative_equation(),
                    });
                }
                (s, f, 0)
            }
        }
    };
    let k = match &held_values {
        Some(v) => SymCsc {
            pattern: k.pattern,
            values: v,
        },
        None => k,
    };
    let n_hi = match window.hi {
        Some(h) => {
            let (_, f) = factor_near(symbolic, &k, &m, h, scale, &mut stats)?;
            Some(f.inertia().negative)
        }
        None => None,
    };
    let range_count = n_hi.map(|c| c.saturating_sub(n_lo));
    let target = match (range_count, window.count) {
        (Some(r), Some(c)) => r.min(c),
        (Some(r), None) => r,
        (None, Some(c)) => c.min(n),
        (None, None) => 0,
    };
    let mut locked = Basis::new(n);
    let mut values: Vec<f64> = Vec::new();
    // The first operator's shift lies below every wanted eigenvalue (0, a small negative
    // shift or lambda(V1)): it is kept for the final refinement, where a shift inside the
    // spectrum would amplify one eigenvector in every column.
    let first_op = Operator {
        fac: first,
        m,
        sigma,
    };
    let mut later: Option<Operator> = None;
    let mut shifts = Vec::new();
    let mut sturm = SturmCheck {
        lower: window.lo,
        upper: hi,
        count: target,
        found: 0,
    };
    let t_it = std::time::Instant::now();
    let f_before = stats.factor_s;
    let rounds = if target == 0 { 0 } else { params.max_shifts };
    let mut stalls = 0usize;
    // Speculative Sturm check (lowest ND, at least two threads): once the first run's lowest
    // ND Ritz values are accurate, the Sturm factorization at a point between the ND-th and
    // the next one runs on a second thread while Lanczos finishes. The proof is the same
    // (every eigenvalue below mu found, at least ND of them); if it does not hold at the
    // end (mu above an unconverged eigenvalue), the normal check runs.
    // Only where the kernels are sequential (below factor::PAR_MIN_ORDER): next to faer's
    // parallel kernels the extra thread oversubscribes the cores (measured slower: 50,700 DOF
    // 8.75 s instead of 7.36 s).
    //
    // The check point is chosen the same way with one thread: it is then factored in
    // sequence when the Sturm check is due, so the shift sequence and the results do not
    // depend on the thread count (a different check point could prove completeness on one
    // pool and start another round on the other).
    let spawn_spec = rayon::current_num_threads() >= 2;
    let speculate = n < super::factor::PAR_MIN_ORDER
        && window.hi.is_none()
        && window.count.is_some()
        && target > 0;
    let mut spec_factor_s = 0.0;
    let mut spec_wait_s = 0.0;
    let loop_result: Result<(), EigenError> = std::thread::scope(|scope| {
        type Spec = Result<(f64, usize, EigenStats), EigenError>;
        let mut spec: Option<std::thread::ScopedJoinHandle<'_, Spec>> = None;
        // One thread: the speculative point, factored when the check is due.
        let mut spec_point: Option<f64> = None;
        for round in 0..rounds {
            shifts.push(sigma);
            stats.shifts += 1;
            let need = target.saturating_sub(values.len()).max(1);
            // Basis size: generous (a restart loses the Krylov space, and a new shift costs a
            // factorization), bounded by ~3.2 GB of V and M V (200 vectors at 1M DOF).
            let mem_cap = (3.2e9 / (16.0 * n.max(1) as f64)) as usize;
            let max_dim = (4 * need + 10 * params.block.max(1))
                .clamp(60, 800)
                .min(mem_cap.max(2 * need + 2 * params.block.max(1)));
            let goal = RunGoal {
                lo,
                hi,
                need,
                max_dim,
            };
            let op = later.as_ref().unwrap_or(&first_op);
            let res = {
                let mut probe = |c: &[(f64, f64)]| {
                    if !speculate || spec.is_some() || spec_point.is_some() || round > 0 {
                        return;
                    }
                    if let Some(mu) = speculative_point(c, target, scale) {
                        if !spawn_spec {
                            spec_point = Some(mu);
                            return;
                        }
                        let (kk, mm) = (k, m);
                        spec = Some(scope.spawn(move || {
                            let mut st = EigenStats::default();
                            let (mu, f) = factor_near(symbolic, &kk, &mm, mu, scale, &mut st)?;
                            Ok((mu, f.inertia().negative, st))
                        }));
                    }
                };
                run(op, &locked, &goal, params, &mut rng, &mut stats, &mut probe)
            };
            let mut next = res.next;
            for (lam, x, mx) in res.pairs {
                // Re-normalise (locking keeps later runs M-orthogonal to it).
                let nrm = dot(&x, &mx).max(0.0).sqrt();
                if nrm > 0.0 {
                    let x: Vec<f64> = x.iter().map(|v| v / nrm).collect();
                    let mx: Vec<f64> = mx.iter().map(|v| v / nrm).collect();
                    locked.push(&x, &mx);
                    values.push(lam);
                }
            }
            // Completeness.
            let mut sorted: Vec<f64> = values.clone();
            sorted.sort_by(f64::total_cmp);
            if let Some(rc) = range_count {
                let found = sorted.iter().filter(|l| **l >= lo && **l <= hi).count();
                sturm.count = rc;
                sturm.found = found;
                if found >= rc && window.count.is_none_or(|c| found >= c.min(rc)) {
                    break;
                }
                if window.count.is_some_and(|c| c < rc && found >= c) {
                    // Lowest `count` of a larger range: prove the count below a point above them.
                    if let Some(chk) = check_below(
                        symbolic, &k, &m, &sorted, target, next, n_lo, scale, &mut stats,
                    )? {
                        sturm = SturmCheck {
                            lower: window.lo,
                            ..chk
                        };
                        if sturm.passed() {
                            break;
                        }
                    }
                }
            } else if sorted.len() >= target {
                let mut spec_chk = None;
                let joined = if let Some(h) = spec.take() {
                    let tw = std::time::Instant::now();
                    let joined = h.join().ok();
                    spec_wait_s += tw.elapsed().as_secs_f64();
                    joined
                } else {
                    spec_point.take().map(|mu| {
                        let mut st = EigenStats::default();
                        let r = factor_near(symbolic, &k, &m, mu, scale, &mut st)
                            .map(|(mu, f)| (mu, f.inertia().negative, st));
                        if let Ok((_, _, st)) = &r {
                            // Sequential: its time is not overlapped (cancels the += below).
                            spec_factor_s -= st.factor_s;
                        }
                        r
                    })
                };
                if let Some(Ok((mu, neg, st))) = joined {
                    stats.factorizations += st.factorizations;
                    stats.factor_s += st.factor_s;
                    stats.sturm_factor_s += st.factor_s;
                    spec_factor_s += st.factor_s;
                    let count = neg.saturating_sub(n_lo);
                    let found = sorted.iter().filter(|l| **l < mu).count();
                    if found >= target && count == found {
                        spec_chk = Some(SturmCheck {
                            lower: None,
                            upper: mu,
                            count,
                            found,
                        });
                    }
                }
                let chk = match spec_chk {
                    Some(c) => Some(c),
                    None => check_below(
                        symbolic, &k, &m, &sorted, target, next, n_lo, scale, &mut stats,
                    )?,
                };
                if let Some(chk) = chk {
                    sturm = SturmCheck {
                        lower: window.lo,
                        ..chk
                    };
                    if sturm.passed() {
                        break;
                    }
                }
            }
            if round + 1 == params.max_shifts {
                break;
            }
            // Next shift: keep it if some eigenvalue below the converged ones was missed (a new
            // random start at the same shift finds it: everything found is locked); otherwise move
            // up to between the highest converged and the next estimate.
            let top = sorted.last().copied();
            let missing_below = sturm.count > sturm.found && sorted.len() >= target;
            if missing_below {
                stalls += 1;
                // A second miss at the same shift: move the operator next to the check point,
                // where the missed eigenvalue (below it, not locked) is then the nearest.
                if stalls >= 2 && sturm.upper.is_finite() {
                    sigma = sturm.upper - 1e-3 * (sturm.upper - sigma).abs();
                    stalls = 0;
                }
            } else {
                stalls = 0;
                if let Some(t) = top {
                    let nxt = next
                        .take()
                        .unwrap_or(t + (t - sigma).abs().max(1e-6 * scale));
                    let cand = 0.5 * (t + nxt);
                    if cand > sigma {
                        sigma = cand;
                    }
                }
            }
            let (s, f) = factor_near(symbolic, &k, &m, sigma, scale, &mut stats)?;
            sigma = s;
            later = Some(Operator { fac: f, m, sigma });
        }
        Ok(())
    });
    loop_result?;
    // The speculative factorization overlapped the iterations: only the wait for it counts.
    stats.iterate_s =
        t_it.elapsed().as_secs_f64() - (stats.factor_s - f_before - spec_factor_s) - spec_wait_s;
    // Sort, select.
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|a, b| values[*a].total_cmp(&values[*b]));
    order.retain(|&i| values[i] >= lo && values[i] <= hi);
    let keep = order.len().min(target);
    order.truncate(keep);
    let x: Vec<f64> = order.iter().flat_map(|&i| locked.col(i).to_vec()).collect();
    let mx: Vec<f64> = order
        .iter()
        .flat_map(|&i| locked.mx[i * n..(i + 1) * n].to_vec())
        .collect();
    let t_ref = std::time::Instant::now();
    let solve_before = stats.solve_s;
    let refined = refine(&first_op, &mx, keep, &mut stats);
    stats.solve_s = solve_before;
    stats.refine_s = t_ref.elapsed().as_secs_f64();
    let (out_values, vectors) = match refined {
        Some(r) => r,
        None => (
            order.iter().map(|&i| values[i]).collect(),
            Mat::<f64>::from_fn(n, keep, |r, c| x[c * n + r]),
        ),
    };
    if !sturm.passed() {
        return Err(EigenError::Incomplete {
            shifts: stats.shifts,
            count: sturm.count,
            found: sturm.found,
        });
    }
    Ok(EigenSolution {
        values: out_values,
        vectors,
        sturm,
        stats,
        shifts,
        mechanisms,
    })
}

/// Relative residual estimate the lowest ND Ritz values need before the speculative Sturm
/// factorization starts (their Ritz values are then accurate to about its square).
const SPECULATE_EST: f64 = 1e-5;

/// Point for a speculative Sturm check from the current Ritz candidates (lambda, relative
/// residual estimate), ascending: halfway between the `target`-th and the next distinct one,
/// once the lowest `target` have estimates <= [`SPECULATE_EST`] (their Ritz values are then
/// accurate to about 1e-10, and only decrease further) and the next one <= 1e-3.
fn speculative_point(c: &[(f64, f64)], target: usize, scale: f64) -> Option<f64> {
    if target == 0
        || c.len() <= target
        || c[..target]
            .iter()
            .any(|x| x.1.is_nan() || x.1 > SPECULATE_EST)
    {
        return None;
    }
    let lt = c[target - 1].0;
    let tol = 1e-6 * lt.abs().max(1e-12 * scale);
    let next = c[target..].iter().find(|x| x.0 - lt > tol)?;
    if next.1.is_nan() || next.1 > 1e-3 {
        return None;
    }
    Some(lt + 0.5 * (next.0 - lt))
}

/// Sturm count at a point mu above the `target`-th lowest found eigenvalue (between it and
/// the next found one or estimate): count = n(mu) - n_lo eigenvalues exist below mu; found =
/// how many the solver has below mu.
#[allow(clippy::too_many_arguments)]
fn check_below(
    symbolic: &SymbolicFactor,
    k: &SymCsc,
    m: &SymCsc,
    sorted: &[f64],
    target: usize,
    next: Option<f64>,
    n_lo: usize,
    scale: f64,
    stats: &mut EigenStats,
) -> Result<Option<SturmCheck>, EigenError> {
    if target == 0 || sorted.len() < target {
        return Ok(None);
    }
    let lt = sorted[target - 1];
    // Above the target-th and above every copy of it (repeated roots split by rounding).
    let tol = 1e-6 * lt.abs().max(1e-12 * scale);
    let mut idx = target;
    while idx < sorted.len() && sorted[idx] - lt <= tol {
        idx += 1;
    }
    let above = sorted.get(idx).copied();
    let up = match (above, next) {
        (Some(a), Some(b)) => a.min(b),
        (Some(a), None) => a,
        (None, Some(b)) => b,
        (None, None) => lt + 0.02 * lt.abs().max(1e-6 * scale),
    };
    let up = if up > lt + tol {
        up
    } else {
        lt + 0.02 * lt.abs().max(1e-6 * scale)
    };
    let mu = lt + 0.5 * (up - lt);
    let f_before = stats.factor_s;
    let (mu, f) = factor_near(symbolic, k, m, mu, scale, stats)?;
    stats.sturm_factor_s += stats.factor_s - f_before;
    let count = f.inertia().negative.saturating_sub(n_lo);
    let found = sorted.iter().filter(|l| **l < mu).count();
    Ok(Some(SturmCheck {
        lower: None,
        upper: mu,
        count,
        found,
    }))
}

/// One step of shift-invert subspace iteration with Rayleigh-Ritz on the accepted vectors:
/// Y = Op X, then K q = lambda M q projected on span(Y). It damps what is left of the high
/// modes in each Ritz vector by (lambda_i - sigma) / (lambda_high - sigma), which is what
/// the residual ||K x - lambda M x|| sees, and re-separates repeated roots cleanly. `None` if
/// the projected mass is not positive definite (then the Lanczos pairs are kept).
fn refine(
    op: &Operator,
    mx: &[f64],
    cols: usize,
    stats: &mut EigenStats,
) -> Option<(Vec<f64>, Mat<f64>)> {
    let n = op.m.n();
    if cols == 0 {
        return None;
    }
    let mut y = op.apply_to_mx(mx, cols, stats);
    let mut my = vec![0.0; n * cols];
    op.m.mul_block(&y, &mut my);
    // K Y = (K - sigma M) Y + sigma M Y = M X + sigma M Y: no sparse product with K (the
    // solve is backward stable, so the Rayleigh quotients keep their accuracy).
    let mut ky: Vec<f64> = mx[..n * cols]
        .iter()
        .zip(&my)
        .map(|(a, b)| a + op.sigma * b)
        .collect();
    for c in 0..cols {
        let nrm = dot(&y[c * n..(c + 1) * n], &my[c * n..(c + 1) * n])
            .max(0.0)
            .sqrt();
        if nrm.is_nan() || nrm <= 0.0 {
            return None;
        }
        y[c * n..(c + 1) * n].iter_mut().for_each(|v| *v /= nrm);
        my[c * n..(c + 1) * n].iter_mut().for_each(|v| *v /= nrm);
        ky[c * n..(c + 1) * n].iter_mut().for_each(|v| *v /= nrm);
    }
    let p = par_for(n);
    let mut g = Mat::<f64>::zeros(cols, cols);
    let mut kr = Mat::<f64>::zeros(cols, cols);
    matmul(
        g.as_mut(),
        Accum::Replace,
        view(&y, n, cols).transpose(),
        view(&my, n, cols),
        1.0,
        p,
    );
    matmul(
        kr.as_mut(),
        Accum::Replace,
        view(&y, n, cols).transpose(),
        view(&ky, n, cols),
        1.0,
        p,
    );
    let g = Mat::<f64>::from_fn(cols, cols, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
    let kr = Mat::<f64>::from_fn(cols, cols, |i, j| 0.5 * (kr[(i, j)] + kr[(j, i)]));
    // Whitening of the projected mass: G = U S U^T, W = U S^-1/2.
    let (s, u) = sym_eig(&g)?;
    let smax = (0..cols).map(|i| s[i]).fold(0.0f64, f64::max);
    if (0..cols).any(|i| s[i].is_nan() || s[i] <= 1e-10 * smax) {
        return None;
    }
    let w = Mat::<f64>::from_fn(cols, cols, |i, j| u[(i, j)] / s[j].sqrt());
    let mut c1 = Mat::<f64>::zeros(cols, cols);
    matmul(c1.as_mut(), Accum::Replace, kr.as_ref(), w.as_ref(), 1.0, p);
    let mut c = Mat::<f64>::zeros(cols, cols);
    matmul(
        c.as_mut(),
        Accum::Replace,
        w.transpose(),
        c1.as_ref(),
        1.0,
        p,
    );
    let c = Mat::<f64>::from_fn(cols, cols, |i, j| 0.5 * (c[(i, j)] + c[(j, i)]));
    let (lam, cu) = sym_eig(&c)?;
    let mut wq = Mat::<f64>::zeros(cols, cols);
    matmul(wq.as_mut(), Accum::Replace, w.as_ref(), cu.as_ref(), 1.0, p);
    let mut out = Mat::<f64>::zeros(n, cols);
    matmul(
        out.as_mut(),
        Accum::Replace,
        view(&y, n, cols),
        wq.as_ref(),
        1.0,
        p,
    );
    Some((lam, out))
}
