#!/usr/bin/env python3
"""Write the closed-form verification decks in decks/verification/.

Each deck's header states the closed form; the expected numbers are computed again in
tests/verification.rs from the same formulas, not read from the deck. Run from the project
root: python3 tools/make_verification_decks.py
"""
from __future__ import annotations

import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(__file__))
from bdfw import Deck  # noqa: E402

OUT = os.path.join(os.path.dirname(__file__), "..", "decks", "verification")
E, NU, RHO = 2.1e11, 0.3, 7850.0


def case(d: Deck, spc=1, load=1, extra=()):
    d.case += ["SUBCASE 1", f"SPC = {spc}", f"LOAD = {load}", "DISP = ALL", "SPCFORCE = ALL",
               "FORCE = ALL", "STRESS = ALL", *extra]


def axial_bar():
    # delta = P L / (E A): 10 CBAR, P = 1e4 N, L = 2 m, A = 1e-4 m^2
    L, A, P, n = 2.0, 1e-4, 1e4, 10
    d = Deck(101, "axial bar PL/EA")
    d.comment(f"axial_bar: {n} CBAR along x, L={L} A={A} E={E}, P={P} at the free end")
    d.comment(f"closed form: tip T1 = P L / (E A) = {P*L/(E*A):.9e}; axial force = P everywhere")
    case(d)
    d.card("MAT1", 1, E, None, NU, RHO)
    d.card("PBAR", 1, 1, A, 1e-8, 1e-8, 2e-8)
    for i in range(n + 1):
        d.card("GRID", i + 1, None, L * i / n, 0.0, 0.0)
    for i in range(n):
        d.card("CBAR", i + 1, 1, i + 1, i + 2, 0.0, 1.0, 0.0)
    d.card("SPC1", 1, 123456, 1)
    d.card("SPC1", 1, 23456, *range(2, n + 2))
    d.card("FORCE", 1, n + 1, 0, P, 1.0, 0.0, 0.0)
    return d


def pinned_span():
    # simply supported span from pin flags: both end grids clamped, the end elements release
    # bending rotations (PA = 56 at the first element, PB = 56 at the last); central load P:
    # delta_mid = P L^3 / (48 E I), end rotation = P L^2 / (16 E I)
    L, n, P, I = 2.0, 10, 1000.0, 8e-9
    d = Deck(101, "simply supported span from pin flags")
    d.comment(f"pinned_span: {n} CBAR, L={L}, I1=I2={I}, E={E}; grids 1 and {n+1} clamped (123456)")
    d.comment("element 1 PA=56 and element n PB=56 release the bending moments at the supports")
    d.comment(f"closed form: mid-span T2 = -P L^3/(48 E I) = {-P*L**3/(48*E*I):.9e} for Fy = -P")
    case(d)
    d.card("MAT1", 1, E, None, NU, RHO)
    d.card("PBAR", 1, 1, 2e-4, I, I, 1e-8)
    for i in range(n + 1):
        d.card("GRID", i + 1, None, L * i / n, 0.0, 0.0)
    for i in range(n):
        pa = 56 if i == 0 else None
        pb = 56 if i == n - 1 else None
        if pa or pb:
            d.card("CBAR", i + 1, 1, i + 1, i + 2, 0.0, 1.0, 0.0, None, pa, pb)
        else:
            d.card("CBAR", i + 1, 1, i + 1, i + 2, 0.0, 1.0, 0.0)
    d.card("SPC1", 1, 123456, 1, n + 1)
    d.card("FORCE", 1, n // 2 + 1, 0, P, 0.0, -1.0, 0.0)
    return d


def spring_chain_static():
    # 5 springs in series k_i = 1000 i N/m, F = 10 N at the free end:
    # tip displacement = F sum(1/k_i); every spring carries F
    d = Deck(101, "spring chain statics")
    ks = [1000.0 * (i + 1) for i in range(5)]
    d.comment("spring_chain_static: grids 1..6 on x, CELAS1/PELAS and CELAS2 in component 1")
    d.comment(f"closed form: T1 at grid 6 = F sum 1/k = {10.0*sum(1/k for k in ks):.9e}; force = 10 N")
    case(d)
    for i in range(6):
        d.card("GRID", i + 1, None, float(i), 0.0, 0.0, None, 23456)
    for i, k in enumerate(ks):
        if i % 2 == 0:
            d.card("PELAS", 10 + i, k)
            d.card("CELAS1", i + 1, 10 + i, i + 1, 1, i + 2, 1)
        else:
            d.card("CELAS2", i + 1, k, i + 1, 1, i + 2, 1)
    d.card("SPC1", 1, 1, 1)
    d.card("FORCE", 1, 6, 0, 10.0, 1.0, 0.0, 0.0)
    return d


def genel_vs_springs():
    # Two identical two-DOF systems side by side: grid 2 hangs on a GENEL (stiffness form,
    # S = I: K acts on u2 - u1), grid 12 on two CELAS2 springs to grid 11 along the principal
    # axes of K, which are the axes of CORD2R 1 (the CD system of grids 11 and 12).
    # K = [[2e6, -5e5], [-5e5, 1e6]] has eigenvalues 1.5e6 +- sqrt(0.5e12) with the first
    # eigenvector at -22.5 deg from x. Both grids must move by u = K^-1 F (basic).
    d = Deck(101, "GENEL equals equivalent springs")
    k11, k12, k22 = 2.0e6, -5.0e5, 1.0e6
    lam1 = 1.5e6 + math.sqrt(0.5e12)
    lam2 = 1.5e6 - math.sqrt(0.5e12)
    th = math.radians(-22.5)
    d.comment("genel_vs_springs: grid 2 (GENEL to grid 1) and grid 12 (principal springs to grid 11)")
    d.comment("K = [[2e6, -5e5], [-5e5, 1e6]] on (T1, T2); principal stiffnesses")
    d.comment(f"{lam1:.6e}, {lam2:.6e} along CORD2R 1 rotated -22.5 deg about z")
    case(d)
    d.card("CORD2R", 1, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, math.cos(th), math.sin(th), 0.0)
    d.card("GRID", 1, None, 0.0, 0.0, 0.0)
    d.card("GRID", 2, None, 1.0, 0.0, 0.0, None, 3456)
    d.card("GRID", 11, None, 0.0, 5.0, 0.0, 1)
    d.card("GRID", 12, None, 1.0, 5.0, 0.0, 1, 3456)
    d.card("GENEL", 1, None, 2, 1, 2, 2, None, None, "UD", 1, 1, 1, 2, None, None, None,
           "K", k11, k12, k22, None, None, None, None, "S", 1.0, 0.0, 0.0, 1.0)
    d.card("CELAS2", 11, lam1, 12, 1, 11, 1)
    d.card("CELAS2", 12, lam2, 12, 2, 11, 2)
    d.card("SPC1", 1, 123456, 1, 11)
    d.card("FORCE", 1, 2, 0, 1.0, 100.0, 50.0, 0.0)
    d.card("FORCE", 1, 12, 0, 1.0, 100.0, 50.0, 0.0)
    return d


def hexa_cantilever(nx=20, ny=2, nz=2, isop=None, name="hexa8_cantilever"):
    # Slender cantilever of hexa8: L=1, b=h=0.1 (L/h = 10); tip shear P=1000 N in y spread
    # uniformly over the tip nodes (consistent for bilinear faces: corner/edge/interior weights).
    # Timoshenko: delta = P L^3/(3 E I) + P L/(kappa G A), kappa = 5/6.
    L, b, h, P = 1.0, 0.1, 0.1, 1000.0
    d = Deck(101, "hexa8 cantilever tip shear")
    I = b * h**3 / 12
    G = E / (2 * (1 + NU))
    dt = P * L**3 / (3 * E * I) + P * L / (5 / 6 * G * b * h)
    d.comment(f"{name}: {nx}x{ny}x{nz} CHEXA, L={L} b={b} h={h}, E={E} nu={NU}, tip Fy={P}")
    d.comment(f"Timoshenko tip deflection P L^3/(3EI) + P L/(kGA) = {dt:.9e}")
    case(d)
    d.card("MAT1", 1, E, None, NU, RHO)
    d.card("PSOLID", 1, 1, None, None, None, isop)
    gid = lambda i, j, k: 1 + i + (nx + 1) * (j + (ny + 1) * k)
    for k in range(nz + 1):
        for j in range(ny + 1):
            for i in range(nx + 1):
                d.card("GRID", gid(i, j, k), None, L * i / nx, h * j / ny - h / 2, b * k / nz - b / 2)
    eid = 1
    for k in range(nz):
        for j in range(ny):
            for i in range(nx):
                g = [gid(i, j, k), gid(i + 1, j, k), gid(i + 1, j + 1, k), gid(i, j + 1, k),
                     gid(i, j, k + 1), gid(i + 1, j, k + 1), gid(i + 1, j + 1, k + 1), gid(i, j + 1, k + 1)]
                d.card("CHEXA", eid, 1, *g)
                eid += 1
    root = [gid(0, j, k) for k in range(nz + 1) for j in range(ny + 1)]
    d.card("SPC1", 1, 123, *root)
    for k in range(nz + 1):
        for j in range(ny + 1):
            wj = 0.5 if j in (0, ny) else 1.0
            wk = 0.5 if k in (0, nz) else 1.0
            d.card("FORCE", 1, gid(nx, j, k), 0, P * wj * wk / (ny * nz), 0.0, 1.0, 0.0)
    return d, dt


def distorted_block_nodes(n=2, seed=7, amp=0.15):
    """Grid of (n+1)^3 nodes in the unit cube with interior nodes moved randomly."""
    rnd = random.Random(seed)
    pts = {}
    for k in range(n + 1):
        for j in range(n + 1):
            for i in range(n + 1):
                x = [i / n, j / n, k / n]
                interior = all(0 < t < n for t in (i, j, k))
                if interior:
                    x = [c + amp / n * (2 * rnd.random() - 1) for c in x]
                pts[(i, j, k)] = x
    return pts


def patch(kind: str):
    # Constant-strain patch test: u = eps . x enforced on the boundary nodes (SPC with D),
    # interior nodes free. Exact FE answer: every interior node has u = eps . x and every
    # element has the stress D eps.
    eps = [[1e-3, 2e-4, -3e-4], [2e-4, -5e-4, 1e-4], [-3e-4, 1e-4, 4e-4]]  # symmetric
    n = 2
    pts = distorted_block_nodes(n)
    d = Deck(101, f"constant strain patch test {kind}")
    d.comment(f"patch_{kind}: unit cube, {n}^3 cells, interior node distorted; boundary u = eps x")
    d.comment(f"eps = {eps}")
    d.comment("exact: interior displacement = eps x; stresses uniform = D eps")
    d.case += ["SUBCASE 1", "SPC = 1", "DISP = ALL", "SPCFORCE = ALL", "STRESS = ALL"]
    d.card("MAT1", 1, E, None, NU, RHO)
    d.card("PSOLID", 1, 1)
    gid = {}
    nid = 1
    for key, x in sorted(pts.items(), key=lambda kv: (kv[0][2], kv[0][1], kv[0][0])):
        gid[key] = nid
        d.card("GRID", nid, None, *x)
        nid += 1
    coords = {gid[k]: v for k, v in pts.items()}
    # midside nodes for tetra10 (straight edges between possibly distorted corners)
    mid = {}

    def midnode(a, b):
        nonlocal nid
        key = (min(a, b), max(a, b))
        if key not in mid:
            xa, xb = coords[a], coords[b]
            x = [(p + q) / 2 for p, q in zip(xa, xb)]
            mid[key] = nid
            coords[nid] = x
            d.card("GRID", nid, None, *x)
            nid += 1
        return mid[key]

    eid = 1
    for k in range(n):
        for j in range(n):
            for i in range(n):
                c = [gid[(i, j, k)], gid[(i + 1, j, k)], gid[(i + 1, j + 1, k)], gid[(i, j + 1, k)],
                     gid[(i, j, k + 1)], gid[(i + 1, j, k + 1)], gid[(i + 1, j + 1, k + 1)], gid[(i, j + 1, k + 1)]]
                if kind == "hexa8":
                    d.card("CHEXA", eid, 1, *c)
                    eid += 1
                elif kind == "penta6":
                    for tri in ((0, 1, 2), (0, 2, 3)):
                        d.card("CPENTA", eid, 1, c[tri[0]], c[tri[1]], c[tri[2]],
                               c[tri[0] + 4], c[tri[1] + 4], c[tri[2] + 4])
                        eid += 1
                else:
                    # 6 tets per hexa along the 0-6 diagonal (conforming across cells)
                    for t in ((0, 1, 2, 6), (0, 2, 3, 6), (0, 3, 7, 6), (0, 7, 4, 6), (0, 4, 5, 6), (0, 5, 1, 6)):
                        g = [c[t[0]], c[t[1]], c[t[2]], c[t[3]]]
                        if kind == "tetra10":
                            e = [midnode(g[0], g[1]), midnode(g[1], g[2]), midnode(g[0], g[2]),
                                 midnode(g[0], g[3]), midnode(g[1], g[3]), midnode(g[2], g[3])]
                            d.card("CTETRA", eid, 1, *g, *e)
                        else:
                            d.card("CTETRA", eid, 1, *g)
                        eid += 1
    # boundary nodes: on the cube faces
    for g, x in sorted(coords.items()):
        on_face = any(abs(t) < 1e-12 or abs(t - 1) < 1e-12 for t in x)
        if on_face:
            u = [sum(eps[r][s] * x[s] for s in range(3)) for r in range(3)]
            for comp in range(3):
                d.card("SPC", 1, g, comp + 1, u[comp])
    return d


def thick_cylinder(nr=8, nt=16, a=0.1, b=0.2, t=0.02, p=1.0e7):
    # Lame thick cylinder under internal pressure p in plane strain (w = 0 on both z faces):
    # u_r(r) = p a^2 (1 + nu) / (E (b^2 - a^2)) * ((1 - 2 nu) r + b^2 / r)
    # (Timoshenko & Goodier, Theory of Elasticity, sec. 28). Quarter ring of hexa8, symmetry
    # planes x = 0 and y = 0, PLOAD4 on the inner faces (positive p acts into the element).
    d = Deck(101, "Lame thick cylinder, plane strain")
    ur = lambda r: p * a * a * (1 + NU) / (E * (b * b - a * a)) * ((1 - 2 * NU) * r + b * b / r)
    d.comment(f"thick_cylinder: quarter ring {nr}x{nt}x1 CHEXA, a={a} b={b} t={t}, p={p}, E={E} nu={NU}")
    d.comment(f"closed form (Lame, plane strain): u_r(a) = {ur(a):.9e}, u_r(b) = {ur(b):.9e}")
    case(d)
    d.card("MAT1", 1, E, None, NU, RHO)
    d.card("PSOLID", 1, 1)
    gid = lambda i, j, k: 1 + i + (nr + 1) * (j + (nt + 1) * k)
    for k in range(2):
        for j in range(nt + 1):
            th = 0.5 * math.pi * j / nt
            for i in range(nr + 1):
                r = a + (b - a) * i / nr
                d.card("GRID", gid(i, j, k), None, r * math.cos(th), r * math.sin(th), t * k)
    eid = 1
    for j in range(nt):
        for i in range(nr):
            g = [gid(i, j, 0), gid(i + 1, j, 0), gid(i + 1, j + 1, 0), gid(i, j + 1, 0),
                 gid(i, j, 1), gid(i + 1, j, 1), gid(i + 1, j + 1, 1), gid(i, j + 1, 1)]
            d.card("CHEXA", eid, 1, *g)
            if i == 0:
                d.card("PLOAD4", 1, eid, p, None, None, None, gid(0, j, 0), gid(0, j + 1, 1))
            eid += 1
    allg = [gid(i, j, k) for k in range(2) for j in range(nt + 1) for i in range(nr + 1)]
    d.card("SPC1", 1, 3, *allg)
    d.card("SPC1", 1, 2, *[gid(i, 0, k) for k in range(2) for i in range(nr + 1)])
    d.card("SPC1", 1, 1, *[gid(i, nt, k) for k in range(2) for i in range(nr + 1)])
    return d


def main():
    os.makedirs(OUT, exist_ok=True)
    decks = {
        "axial_bar_pl_ea": axial_bar(),
        "pinned_span_pin_flags": pinned_span(),
        "spring_chain_static": spring_chain_static(),
        "genel_vs_springs": genel_vs_springs(),
        "hexa8_cantilever_incompatible": hexa_cantilever()[0],
        "patch_hexa8": patch("hexa8"),
        "patch_penta6": patch("penta6"),
        "patch_tetra4": patch("tetra4"),
        "patch_tetra10": patch("tetra10"),
        "lame_thick_cylinder_hexa8": thick_cylinder(),
    }
    full, _ = hexa_cantilever(isop="FULL", name="hexa8_cantilever_full")
    decks["hexa8_cantilever_full"] = full
    for name, d in decks.items():
        d.write(os.path.join(OUT, name + ".bdf"))
        print("wrote", name)


if __name__ == "__main__":
    main()
