#!/usr/bin/env python3
"""Write the FE-core decks compared against MYSTRAN (tests/golden/peer/decks/core_*.bdf).

Run from the project root:  python3 tests/golden/peer/make_core_decks.py
Then store MYSTRAN's displacements as golden JSON (never from the test suite):
    python3 tests/golden/peer/run_mystran.py /work/peers/.venv/bin/python \
        /work/shared/tools/peers/peer.py 'core_*.bdf'

The decks reuse the closed-form verification generators (tools/make_verification_decks.py);
the solid patches use PSOLID IN=2 (full integration, the formulation MYSTRAN's CHEXA/CPENTA
use) so that both codes solve the same discrete problem; a constant-strain patch is exact in
either formulation, which makes them agree to round-off.
"""
import math
import os
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..")
sys.path.insert(0, os.path.join(ROOT, "tools"))
import make_verification_decks as v  # noqa: E402
from bdfw import Deck  # noqa: E402

OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "decks")


def space_frame():
    # A three-member space frame with its grids given in a rotated rectangular system (CP) and
    # a cylindrical one, outputs in a third (CD), and a load given in a rotated system (CID):
    # exercises CORD2R / CORD2C transformations in both codes.
    d = Deck(101, "space frame in CORD2R/CORD2C")
    d.comment("space_frame: 3 CBAR, grids in CP=1 (CORD2R rotated 30 deg about z) and CP=2 (CORD2C)")
    v.case(d)
    d.card("CORD2R", 1, 0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
           math.cos(math.radians(30)), math.sin(math.radians(30)), 0.0)
    d.card("CORD2C", 2, 0, 0.5, 0.0, 0.0, 0.5, 0.0, 1.0, 1.5, 0.0, 0.0)
    d.card("MAT1", 1, v.E, None, v.NU, v.RHO)
    d.card("PBAR", 1, 1, 4e-4, 2e-8, 3e-8, 4e-8)
    d.card("GRID", 1, None, 0.0, 0.0, 0.0)
    d.card("GRID", 2, 1, 1.0, 0.0, 0.0, 2)
    d.card("GRID", 3, 2, 1.0, 90.0, 0.8, 1)
    d.card("GRID", 4, None, 0.0, 1.2, 0.5)
    d.card("CBAR", 1, 1, 1, 2, 0.0, 0.0, 1.0)
    d.card("CBAR", 2, 1, 2, 3, 0.0, 0.0, 1.0)
    d.card("CBAR", 3, 1, 3, 4, 1.0, 0.0, 0.0)
    d.card("SPC1", 1, 123456, 1, 4)
    d.card("FORCE", 1, 2, 1, 500.0, 0.3, -1.0, 0.4)
    d.card("MOMENT", 1, 3, 0, 20.0, 0.0, 1.0, -0.5)
    return d


def solid_patch(kind):
    d = v.patch(kind)
    # full integration (IN=2) so MYSTRAN and gearfe use the same hexa/penta formulation
    d.bulk = [ln.replace("PSOLID         1       1", "PSOLID         1       1       0       2")
              if ln.startswith("PSOLID") else ln for ln in d.bulk]
    return d


def main():
    os.makedirs(OUT, exist_ok=True)
    decks = {
        "core_axial_bar_101": v.axial_bar(),
        "core_pinned_span_101": v.pinned_span(),
        "core_spring_chain_101": v.spring_chain_static(),
        "core_patch_hexa8_101": solid_patch("hexa8"),
        "core_patch_penta6_101": solid_patch("penta6"),
        "core_patch_tetra4_101": v.patch("tetra4"),
        "core_space_frame_cords_101": space_frame(),
    }
    for name, d in decks.items():
        d.write(os.path.join(OUT, name + ".bdf"))
        print("wrote", name)


if __name__ == "__main__":
    main()
