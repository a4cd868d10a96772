//! Fill-reducing orderings for the sparse Cholesky / LDL^T factorizations.
//!
//! Nested dissection (METIS `METIS_NodeND`, vendored C through `metis-sys`) on the
//! *compressed* graph: consecutive equations with identical adjacency (the components of one
//! grid, which the [`Pattern`] keeps together) form one vertex weighted by their count. That
//! cuts the graph METIS sees by about 3x (solids) or 6x (shells, beams) and keeps each grid's
//! components adjacent in the elimination order (denser supernodes). On 3D solid meshes ND
//! needs 3.5-4x fewer flops than AMD (docs/SOLVERS.md).
//!
//! Permutation convention (faer's, CHOLMOD's): `fwd[i]` = original index of new row `i`,
//! `inv[fwd[i]] = i`.

use crate::assembly::Pattern;

/// Which ordering a factorization uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Ordering {
    /// METIS nested dissection on the compressed (grid) graph; AMD for tiny matrices.
    #[default]
    NestedDissection,
    /// faer's built-in approximate minimum degree.
    Amd,
}

/// Below this order faer's AMD is used: on the hexa8 cube (benches/modes.rs, release,
/// loaded 2-core machine) analyse + factor took 25 ms with AMD vs 159 ms with METIS at 3,630
/// DOF, but 31.3 s with AMD vs 8.0 s with METIS at 34,914 DOF.
pub const ND_MIN_ORDER: usize = 10_000;

/// A permutation `fwd` (new -> old) with its inverse `inv` (old -> new).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Permutation {
    pub fwd: Vec<usize>,
    pub inv: Vec<usize>,
}

/// Why an ordering could not be computed.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum OrderingError {
    #[error("matrix too large for 32-bit METIS indices ({0} adjacency entries)")]
    TooLarge(usize),
    #[error("METIS_NodeND failed with status {0}")]
    Metis(i32),
}

/// Full (symmetric, no diagonal) adjacency of the lower-triangle pattern as CSR.
fn full_adjacency(p: &Pattern) -> (Vec<usize>, Vec<usize>) {
    let n = p.n();
    let (cp, ri) = (p.col_ptr(), p.row_idx());
    let mut deg = vec![0usize; n];
    for j in 0..n {
        for &i in &ri[cp[j]..cp[j + 1]] {
            if i != j {
                deg[i] += 1;
                deg[j] += 1;
            }
        }
    }
    let mut ptr = vec![0usize; n + 1];
    for j in 0..n {
        ptr[j + 1] = ptr[j] + deg[j];
    }
    let mut fill = ptr[..n].to_vec();
    let mut adj = vec![0usize; ptr[n]];
    // Column j's rows i > j: the upper neighbours of j are written in ascending i, and row i
    // receives its lower neighbours j in ascending j before any upper ones, so every list ends
    // up sorted.
    for j in 0..n {
        for &i in &ri[cp[j]..cp[j + 1]] {
            if i != j {
                adj[fill[i]] = j;
                fill[i] += 1;
            }
        }
        for &i in &ri[cp[j]..cp[j + 1]] {
            if i != j {
                adj[fill[j]] = i;
                fill[j] += 1;
            }
        }
    }
    (ptr, adj)
}

/// Groups of consecutive equations with identical closed adjacency (adj + self).
fn supervariables(n: usize, ptr: &[usize], adj: &[usize]) -> Vec<usize> {
    // start[g]..start[g+1] are the equations of group g.
    let mut start = vec![0usize];
    let same = |a: usize, b: usize| -> bool {
        // closed neighbourhoods equal <=> open lists equal after swapping a <-> b.
        let (la, lb) = (&adj[ptr[a]..ptr[a + 1]], &adj[ptr[b]..ptr[b + 1]]);
        if la.len() != lb.len() || la.binary_search(&b).is_err() {
            return false;
        }
        let mut ia = la.iter().filter(|&&x| x != b);
        let mut ib = lb.iter().filter(|&&x| x != a);
        loop {
            match (ia.next(), ib.next()) {
                (None, None) => return true,
                (Some(x), Some(y)) if x == y => {}
                _ => return false,
            }
        }
    };
    for j in 1..n {
        if !same(j - 1, j) {
            start.push(j);
        }
    }
    start.push(n);
    start
}

/// METIS nested-dissection ordering of the pattern's (compressed) graph.
pub fn nested_dissection(p: &Pattern) -> Result<Permutation, OrderingError> {
    let n = p.n();
    if n == 0 {
        return Ok(Permutation {
            fwd: Vec::new(),
            inv: Vec::new(),
        });
    }
    let (ptr, adj) = full_adjacency(p);
    let groups = supervariables(n, &ptr, &adj);
    let ng = groups.len() - 1;
    let mut group_of = vec![0usize; n];
    for g in 0..ng {
        group_of[groups[g]..groups[g + 1]].fill(g);
    }
    // Compressed graph: adjacency of each group's first equation, mapped to groups.
    let mut xadj: Vec<i32> = Vec::with_capacity(ng + 1);
    let mut adjncy: Vec<i32> = Vec::new();
    let mut vwgt: Vec<i32> = Vec::with_capacity(ng);
    xadj.push(0);
    for g in 0..ng {
        let e = groups[g];
        let mut last = usize::MAX;
        for &i in &adj[ptr[e]..ptr[e + 1]] {
            let h = group_of[i];
            // Sorted equations map to non-decreasing groups: dedup consecutive.
            if h != g && h != last {
                adjncy.push(i32::try_from(h).map_err(|_| OrderingError::TooLarge(h))?);
                last = h;
            }
        }
        let len = adjncy.len();
        xadj.push(i32::try_from(len).map_err(|_| OrderingError::TooLarge(len))?);
        vwgt.push((groups[g + 1] - groups[g]) as i32);
    }
    let mut nv = i32::try_from(ng).map_err(|_| OrderingError::TooLarge(ng))?;
    let mut perm = vec![0i32; ng];
    let mut iperm = vec![0i32; ng];
    let mut options = [0i32; metis_sys::METIS_NOPTIONS as usize];
    // SAFETY: all arrays have the lengths METIS documents (xadj ng+1, adjncy xadj[ng],
    // vwgt/perm/iperm ng, options METIS_NOPTIONS) and outlive the calls; METIS does not keep
    // pointers after returning.
    let status = unsafe {
        metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
        if adjncy.is_empty() {
            // METIS rejects graphs without edges; any order is optimal.
            for (i, p) in perm.iter_mut().enumerate() {
                *p = i as i32;
            }
            metis_sys::rstatus_et_METIS_OK
        } else {
            metis_sys::METIS_NodeND(
                &mut nv,
                xadj.as_mut_ptr(),
                adjncy.as_mut_ptr(),
                vwgt.as_mut_ptr(),
                options.as_mut_ptr(),
                perm.as_mut_ptr(),
                iperm.as_mut_ptr(),
            )
        }
    };
    if status != metis_sys::rstatus_et_METIS_OK {
        return Err(OrderingError::Metis(status));
    }
    // METIS (ometis.c): iperm[old] = new position, perm[new] = old, i.e. perm is faer's
    // `fwd` on the compressed graph; expand each group to its equations.
    let mut fwd = Vec::with_capacity(n);
    for &g in &perm {
        let g = g as usize;
        fwd.extend(groups[g]..groups[g + 1]);
    }
    let mut inv = vec![0usize; n];
    for (new, &old) in fwd.iter().enumerate() {
        inv[old] = new;
    }
    Ok(Permutation { fwd, inv })
}
