#!/usr/bin/env python3
"""scipy eigsh shift-invert (ARPACK) with a CHOLMOD factorization on gearfe's exported K, M.

    /work/peers/.venv/bin/python tools/bench/eigsh_cholmod.py DIR [--modes 20] [--sigma 0] [--tol 1e-10]

DIR holds K.mtx and M.mtx (Matrix Market, lower triangle, symmetric) written by
`gearfe bench --export-mtx DIR DECK`. The anchor of /work/shared/design/rust-deps.md section 4:
CHOLMOD (scikit-sparse 0.4.16, its default ordering = best of AMD/METIS, OpenBLAS 1 thread)
factors K - sigma M once; eigsh(K, k, M, sigma, which='LM', OPinv=factor) runs ARPACK's
shift-invert mode. Prints one JSON line: phase CPU and wall times [s], nnz(L), frequencies [Hz],
max relative residual ||K x - lambda M x|| / ||K x||.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np
import scipy
import scipy.io
import scipy.sparse as sp
import scipy.sparse.linalg as sla
from sksparse.cholmod import cholesky


def clock():
    return time.perf_counter(), time.process_time()


def since(t):
    w, c = clock()
    return round(w - t[0], 4), round(c - t[1], 4)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir", type=Path)
    ap.add_argument("--modes", type=int, default=20)
    ap.add_argument("--sigma", type=float, default=0.0)
    ap.add_argument("--tol", type=float, default=1e-10,
                    help="ARPACK relative Ritz-value tolerance (gearfe's Lanczos uses the same test)")
    a = ap.parse_args()
    out = {"solver": "scipy eigsh + CHOLMOD", "scipy": scipy.__version__, "numpy": np.__version__}
    t = clock()
    k = scipy.io.mmread(a.dir / "K.mtx").tocsc()
    m = scipy.io.mmread(a.dir / "M.mtx").tocsc()
    # symmetric Matrix Market: mmread returns the full matrix already
    out["read_wall_s"], out["read_cpu_s"] = since(t)
    out["n"], out["nnz_k_full"] = k.shape[0], int(k.nnz)
    t = clock()
    a_mat = (k - a.sigma * m).tocsc() if a.sigma != 0.0 else k
    f = cholesky(a_mat)
    out["factor_wall_s"], out["factor_cpu_s"] = since(t)
    try:
        out["nnz_l"] = int(f.L().nnz)
    except Exception:  # noqa: BLE001 (L() may be unavailable for supernodal LDL; optional stat)
        out["nnz_l"] = None
    calls = {"n": 0}

    def solve(b):
        calls["n"] += 1
        return f(b)

    op = sla.LinearOperator(k.shape, matvec=solve, dtype=float)
    t = clock()
    vals, vecs = sla.eigsh(k, k=a.modes, M=m, sigma=a.sigma, which="LM", OPinv=op, tol=a.tol)
    out["eigsh_wall_s"], out["eigsh_cpu_s"] = since(t)
    order = np.argsort(vals)
    vals, vecs = vals[order], vecs[:, order]
    kx = k @ vecs
    res = np.linalg.norm(kx - (m @ vecs) * vals, axis=0) / np.linalg.norm(kx, axis=0)
    out["solve_wall_s"] = round(out["factor_wall_s"] + out["eigsh_wall_s"], 4)
    out["solve_cpu_s"] = round(out["factor_cpu_s"] + out["eigsh_cpu_s"], 4)
    out["eigenvalues"] = [float(v) for v in vals]
    out["freqs_hz"] = [math.sqrt(max(v, 0.0)) / (2 * math.pi) for v in vals]
    out["max_residual"] = float(res.max())
    out["tol"], out["sigma"] = a.tol, a.sigma
    out["solves"] = calls["n"]  # single-vector CHOLMOD solves ARPACK asked for
    print(json.dumps(out))


if __name__ == "__main__":
    main()
