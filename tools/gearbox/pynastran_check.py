"""Read the generated gearbox decks with pyNastran and report what it sees.

Usage: python tools/gearbox/pynastran_check.py decks/gearbox/gearbox.bdf decks/gearbox/gearbox-celas.bdf
Writes a JSON summary to stdout (committed as decks/gearbox/pynastran-check.json).
Never called from the test suite.
"""
import json
import sys

import numpy as np
import pyNastran
from pyNastran.bdf.bdf import BDF


def check(path):
    model = BDF(debug=False)
    model.read_bdf(path, xref=True, punch=False)
    cards = {k: v for k, v in sorted(model.card_count.items())}
    from pyNastran.bdf.mesh_utils.mass_properties import mass_properties
    mass, cg, inertia = mass_properties(model)
    out = {
        "deck": path,
        "sol": model.sol,
        "grids": len(model.nodes),
        "elements": len(model.elements),
        "masses": len(model.masses),
        "cards": cards,
        "mass_kg": float(mass),
        "cg_m": [float(x) for x in cg],
        "unknown_cards": sorted(model.reject_count.keys()) if hasattr(model, "reject_count") else [],
    }
    genels = [e for e in model.elements.values() if e.type == "GENEL"]
    if genels:
        mesh = model.elements.get(920001)
        if mesh is not None and mesh.type == "GENEL":
            k = np.array(mesh.k.ravel(), dtype=float) if hasattr(mesh.k, "ravel") else None
            out["mesh_genel_ui"] = [[int(g), int(c)] for g, c in mesh.ul.tolist()] if hasattr(mesh, "ul") else None
            out["mesh_genel_k_values"] = len(k) if k is not None else None
    pins = [e.eid for e in model.elements.values() if e.type == "CBAR" and (e.pa or e.pb)]
    out["cbar_with_pin_flags"] = len(pins)
    return out


if __name__ == "__main__":
    res = {"pyNastran": pyNastran.__version__, "decks": [check(p) for p in sys.argv[1:]]}
    print(json.dumps(res, indent=1))
