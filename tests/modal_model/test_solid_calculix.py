"""The solid grain against CalculiX, an independent FE code, on the Atlas star's cross-section at ν = 0.49
(which its displacement elements handle): the first ten fixed-interface frequencies and the static
torsional stiffness between the bonded ends, on two meshes: the two codes converge to each other (their
difference falls by more than half per refinement) and on the finer mesh agree to 1e-3 (stiffness) and
1.5e-2 (the tenth frequency, 1.03e-2 measured; 1e-3 for the first). docs/VALIDATION.md section 11 has
the converged comparison."""

from __future__ import annotations

import numpy as np
import pytest

from modal_model.grain.bore import Bore, StarBore
from modal_model.grain.continuum import craig_bampton, fixed_face_modes
from modal_model.grain.solid import SolidGrain, solid_mesh
from tests.modal_model.calculix import fixed_interface_frequencies, station_stiffness

NU = 0.49
GRAIN = SolidGrain(0.377, 0.7, Bore(StarBore(6, 0.1564, 0.08, 0.01)), 1757.0, 1.379e6, NU)

pytestmark = pytest.mark.slow  # CalculiX runs: independent FE on its own meshes


def test_calculix_and_ours_converge_to_the_same_frequencies_and_stiffness(tmp_path):
    ends = np.array([0.0, GRAIN.length])
    differences = []
    for radial, angular in ((2, 3), (4, 6)):
        fe = solid_mesh(GRAIN, radial_elements=radial, angular_elements=angular, breaks=ends)
        ours, _ = fixed_face_modes(fe, 10)
        stiffness = craig_bampton(fe, ("aft", "fore"), ends, 0).stiffness[1, 1]
        folder = tmp_path / f"mesh{radial}"
        folder.mkdir()
        theirs = fixed_interface_frequencies(fe, folder, 10, NU)
        their_stiffness = station_stiffness(fe, folder, NU)
        differences.append((np.abs(theirs / ours - 1), abs(their_stiffness / stiffness - 1)))
    (coarse, k_coarse), (fine, k_fine) = differences
    assert (fine < 0.5 * coarse).all() and k_fine < 0.5 * k_coarse
    assert fine[0] < 1e-3 and fine.max() < 1.5e-2 and k_fine < 1e-3
