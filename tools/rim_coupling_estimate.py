#!/usr/bin/env python3
"""Estimate of what the rim coupling between adjacent tooth pairs does to the mean mesh
stiffness of a 1:1 spur pair (docs/COMPLIANCE.md, "Rim coupling").

Input: the summary JSON of `gearfe compliance RIG --neighbour-teeth 1` (line-load body and
contact compliance by profile position, the +-1 neighbours' coupling). Ideal flanks, linear,
every pair in contact loaded, uniform along the face: per roll position the pairs' compliance
matrix C (own = body + contact of both teeth; off-diagonal = both wheels' coupling), the mesh
stiffness 1^T C^-1 1, averaged over one base pitch; with and without the off-diagonal terms.
A check on the independent-pair static TE model, not a replacement for it.
Usage: rim_coupling_estimate.py SUMMARY.json CONTACT_RATIO [TEETH (default 32; 1:1 pairs only)]
"""
import json
import sys


d = json.load(open(sys.argv[1]))
eps = float(sys.argv[2])
ll = d["pinion"]["line_load"]
xi = ll["roll_angle_deg"]
body = ll["body_m2_per_n"]
cxi = ll["contact_roll_angle_deg"]
cont = ll["contact_m2_per_n"]
cp = ll["neighbour_coupling_m2_per_n"]
z = int(sys.argv[3]) if len(sys.argv) > 3 else 32
pitch = 360.0 / z  # angular pitch = base pitch in roll angle [deg]
mid = 0.5 * (xi[0] + xi[-1])
xs, xe = mid - 0.5 * eps * pitch, mid + 0.5 * eps * pitch


def lin(x, xp, fp):
    # linear inter/extrapolation
    i = min(max(sum(1 for v in xp if v < x) - 1, 0), len(xp) - 2)
    t = (x - xp[i]) / (xp[i + 1] - xp[i])
    return fp[i] * (1 - t) + fp[i + 1] * t


def bilin(m, xr, xl):
    # m[resp][load] at roll angles xr (response), xl (load)
    row = [lin(xl, xi, m[r]) for r in range(len(xi))]
    return lin(xr, xi, row)


def sum_inverse(c):
    # 1^T C^-1 1 by Gaussian elimination (C small, symmetric positive definite)
    m = len(c)
    a = [row[:] + [1.0] for row in c]
    for k in range(m):
        for r in range(k + 1, m):
            f = a[r][k] / a[k][k]
            for j in range(k, m + 1):
                a[r][j] -= f * a[k][j]
    x = [0.0] * m
    for k in reversed(range(m)):
        x[k] = (a[k][m] - sum(a[k][j] * x[j] for j in range(k + 1, m))) / a[k][k]
    return sum(x)


def own(x):
    xg = xs + xe - x  # the mate's roll position (1:1)
    return lin(x, xi, body) + lin(xg, xi, body) + lin(x, cxi, cont) + lin(xg, cxi, cont)


def coupling(xa, xb):
    # Response of the tooth at xa to the load on the tooth at xb: the matrix of xa's offset
    # from xb. On the pinion the tooth further along the path (larger roll) is the other's +1,
    # on the gear (roll reversed) its -1.
    off_p = "-1" if xb > xa else "+1"
    off_g = "+1" if xb > xa else "-1"
    ga, gb = xs + xe - xa, xs + xe - xb
    return bilin(cp[off_p], xa, xb) + bilin(cp[off_g], ga, gb)


n = 400
k_ind, k_cpl = [], []
for i in range(n):
    x0 = xs + pitch * (i + 0.5) / n
    pos = [x for x in (x0 - pitch, x0, x0 + pitch, x0 + 2 * pitch) if xs <= x <= xe]
    c = [[own(a) if a == b else coupling(a, b) for b in pos] for a in pos]
    k_cpl.append(sum_inverse(c))
    k_ind.append(sum(1.0 / own(a) for a in pos))
ki, kc = sum(k_ind) / n, sum(k_cpl) / n
print(f"mean mesh stiffness per unit face: independent {ki*1e-9:.3f}, coupled {kc*1e-9:.3f} N/(mm um); coupled / independent {kc/ki:.4f}")
