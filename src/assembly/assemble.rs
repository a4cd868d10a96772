//! Parallel assembly of element matrices into a [`Pattern`], and element-by-element matrix
//! actions (K u) used for enforced displacements and SPC forces without a global K_fs.
//!
//! Element matrices come from a caller-supplied function so the same loop assembles K, M or a
//! tangent matrix. Elements are split into at most [`PARTS`] contiguous chunks whose bounds
//! depend only on the element count; each chunk accumulates into its own value array and the
//! arrays are summed in chunk order, so the values are bit-identical for any thread count
//! (one chunk per thread made the summation order, and the low modes at ~1e-10, depend on it).

use super::pattern::Pattern;
use crate::ids::NodeIdx;
use crate::model::{DofMap, DofState, Element, Model};
use nalgebra::{DMatrix, Matrix3};
use rayon::prelude::*;

/// In which frame an element matrix's components are given.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DofFrame {
    /// Components in the basic system (solids, bars, shells, CONM2, gaps): assembly rotates
    /// each node's translation and rotation triplets into the grid's CD system. Such matrices
    /// must list complete triplets (components 0-2 and/or 3-5) per node.
    Basic,
    /// Components already in each grid's displacement system (CELAS, GENEL).
    Global,
}

/// An element matrix over a list of (node, 0-based component) DOFs.
#[derive(Clone, Debug)]
pub struct ElemMatrix {
    pub dofs: Vec<(NodeIdx, u8)>,
    pub m: DMatrix<f64>,
    pub frame: DofFrame,
}

/// An element that failed, with its index in `Model::elements`.
#[derive(Clone, Debug)]
pub struct ElementFailure {
    pub element: usize,
    pub error: crate::elements::ElemError,
}

/// Rotate a basic-frame element matrix into the grids' CD frames: K_cd = T^T K T with
/// u_basic = T u_cd per node triplet.
pub fn to_global_frames(model: &Model, em: &mut ElemMatrix) {
    if em.frame == DofFrame::Global {
        return;
    }
    let n = em.dofs.len();
    let mut k = 0;
    while k + 2 < n {
        let (node, c) = em.dofs[k];
        if c % 3 == 0 && em.dofs[k + 1] == (node, c + 1) && em.dofs[k + 2] == (node, c + 2) {
            if let Some(t) = model.node(node).frame {
                rotate_block(&mut em.m, k, &t);
            }
            k += 3;
        } else {
            k += 1;
        }
    }
    em.frame = DofFrame::Global;
}

/// Apply T^T (.) T on rows/columns k..k+3.
fn rotate_block(m: &mut DMatrix<f64>, k: usize, t: &Matrix3<f64>) {
    let n = m.nrows();
    // rows: M[k..k+3, :] <- T^T M[k..k+3, :]
    for j in 0..n {
        let v = [m[(k, j)], m[(k + 1, j)], m[(k + 2, j)]];
        for a in 0..3 {
            m[(k + a, j)] = t[(0, a)] * v[0] + t[(1, a)] * v[1] + t[(2, a)] * v[2];
        }
    }
    // columns: M[:, k..k+3] <- M[:, k..k+3] T
    for i in 0..n {
        let v = [m[(i, k)], m[(i, k + 1)], m[(i, k + 2)]];
        for a in 0..3 {
            m[(i, k + a)] = v[0] * t[(0, a)] + v[1] * t[(1, a)] + v[2] * t[(2, a)];
        }
    }
}

/// Most element chunks of one assembly (partial arrays summed in order). Fixed, not the
/// thread count, so the summation order is the same on any pool.
pub const PARTS: usize = 8;

/// Fewest elements per chunk (small models: one chunk, no partial sums).
const MIN_CHUNK: usize = 64;

/// Chunk bounds from the element count alone.
fn chunks(n: usize) -> Vec<std::ops::Range<usize>> {
    let parts = n.div_ceil(MIN_CHUNK).clamp(1, PARTS);
    let size = n.div_ceil(parts).max(1);
    (0..n).step_by(size).map(|s| s..(s + size).min(n)).collect()
}

/// Run `f` on every chunk of `n` elements, at most one chunk per pool thread at a time (so
/// at most `threads` partial arrays live at once), and hand the results to `add` in chunk
/// order.
fn ordered_chunks<T: Send>(
    n: usize,
    f: impl Fn(std::ops::Range<usize>) -> T + Sync,
    mut add: impl FnMut(T),
) {
    let all = chunks(n);
    let wave = rayon::current_num_threads().max(1);
    for group in all.chunks(wave) {
        let parts: Vec<T> = if group.len() == 1 {
            vec![f(group[0].clone())]
        } else {
            group.par_iter().map(|r| f(r.clone())).collect()
        };
        parts.into_iter().for_each(&mut add);
    }
}

/// Assemble the free-free matrix values for `pattern` from element matrices given by `f`
/// (`Ok(None)` = the element contributes nothing to this matrix). All failing elements are
/// returned together.
pub fn assemble<F>(
    model: &Model,
    dofs: &DofMap,
    pattern: &Pattern,
    f: F,
) -> Result<Vec<f64>, Vec<ElementFailure>>
where
    F: Fn(&Element) -> Result<Option<ElemMatrix>, crate::elements::ElemError> + Sync,
{
    let mut fails: Vec<ElementFailure> = Vec::new();
    let mut total: Option<Vec<f64>> = None;
    ordered_chunks(
        model.elements.len(),
        |range| {
            let mut vals = vec![0.0; pattern.nnz()];
            let mut fails = Vec::new();
            let mut eqs: Vec<Option<usize>> = Vec::new();
            for ei in range {
                match f(&model.elements[ei]) {
                    Ok(Some(mut em)) => {
                        to_global_frames(model, &mut em);
                        eqs.clear();
                        eqs.extend(em.dofs.iter().map(|&(n, c)| dofs.eq(n, c).map(|e| e.idx())));
                        for (b, eb) in eqs.iter().enumerate() {
                            let Some(cb) = *eb else { continue };
                            for (a, ea) in eqs.iter().enumerate() {
                                let Some(ra) = *ea else { continue };
                                if ra < cb {
                                    continue;
                                }
                                let v = em.m[(a, b)];
                                if v == 0.0 {
                                    continue;
                                }
                                if let Some(p) = pattern.position(ra, cb) {
                                    vals[p] += v;
                                }
                            }
                        }
                    }
                    Ok(None) => {}
                    Err(error) => fails.push(ElementFailure { element: ei, error }),
                }
            }
            (vals, fails)
        },
        |(v, fl): (Vec<f64>, Vec<ElementFailure>)| {
            fails.extend(fl);
            match &mut total {
                None => total = Some(v),
                Some(t) => t.iter_mut().zip(&v).for_each(|(a, b)| *a += b),
            }
        },
    );
    if !fails.is_empty() {
        fails.sort_by_key(|f| f.element);
        return Err(fails);
    }
    Ok(total.unwrap_or_else(|| vec![0.0; pattern.nnz()]))
}

/// y_g = sum over elements of K_e u_e in the G set (grid CD frames), for a G-set vector `u_g`.
pub fn element_action<F>(
    model: &Model,
    dofs: &DofMap,
    u_g: &[f64],
    f: F,
) -> Result<Vec<f64>, Vec<ElementFailure>>
where
    F: Fn(&Element) -> Result<Option<ElemMatrix>, crate::elements::ElemError> + Sync,
{
    let mut fails = Vec::new();
    let mut y = vec![0.0; dofs.n_g()];
    ordered_chunks(
        model.elements.len(),
        |range| {
            let mut y = vec![0.0; dofs.n_g()];
            let mut fails = Vec::new();
            for ei in range {
                match f(&model.elements[ei]) {
                    Ok(Some(mut em)) => {
                        to_global_frames(model, &mut em);
                        let g: Vec<Option<usize>> =
                            em.dofs.iter().map(|&(n, c)| dofs.g_index(n, c)).collect();
                        let ue: Vec<f64> = g.iter().map(|gi| gi.map_or(0.0, |i| u_g[i])).collect();
                        if ue.iter().all(|v| *v == 0.0) {
                            continue;
                        }
                        for (a, ga) in g.iter().enumerate() {
                            let Some(ga) = ga else { continue };
                            let s: f64 = (0..ue.len()).map(|b| em.m[(a, b)] * ue[b]).sum();
                            y[*ga] += s;
                        }
                    }
                    Ok(None) => {}
                    Err(error) => fails.push(ElementFailure { element: ei, error }),
                }
            }
            (y, fails)
        },
        |(v, fl): (Vec<f64>, Vec<ElementFailure>)| {
            fails.extend(fl);
            y.iter_mut().zip(&v).for_each(|(a, b)| *a += b);
        },
    );
    if !fails.is_empty() {
        fails.sort_by_key(|f| f.element);
        return Err(fails);
    }
    Ok(y)
}

/// Components each node's stiffness elements touch (bit c = component c), in the grid's CD
/// frame: a basic-frame element touching a whole translation (rotation) triplet touches all
/// three CD translations (rotations).
pub fn touched_components<F>(model: &Model, f: F) -> Vec<u8>
where
    F: Fn(&Element) -> Vec<(NodeIdx, u8)>,
{
    let mut mask = vec![0u8; model.nodes.len()];
    for e in &model.elements {
        for (n, c) in f(e) {
            mask[n.idx()] |= 1 << c;
        }
    }
    mask
}

/// Free-set part of a G-set vector.
pub fn free_part(dofs: &DofMap, g: &[f64]) -> Vec<f64> {
    dofs.gather_f(g)
}

/// Constrained-set entries of a G-set vector (zero elsewhere).
pub fn fixed_part(dofs: &DofMap, g: &[f64]) -> Vec<f64> {
    (0..dofs.n_g())
        .map(|i| match dofs.state_g(i) {
            DofState::Fixed { .. } => g[i],
            DofState::Free(_) => 0.0,
        })
        .collect()
}
