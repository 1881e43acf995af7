"""The solid grain against CalculiX, an independent FE code, on the Atlas star's cross-section at ν = 0.49
(which its displacement elements handle).

On our nodes (its C3D10 tetrahedra on our isoparametric mesh, the same conditions): the first ten
fixed-interface frequencies and the static torsional stiffness between the bonded ends on two meshes, the
codes' difference falling by more than half per refinement and the stiffness within 1e-3: a check of the
assembly and the conditions, not of the mesh (it shares the mesh's error).

On its own mesh (20-node hexahedra with reduced integration, graded toward the bore and the fillet,
three meshes at ratio 1.5, Richardson-extrapolated with each mode's observed order): the reference the
mesh's accuracy is checked against. docs/VALIDATION.md section 11 has the same on the Atlas grain."""

from __future__ import annotations

import numpy as np
import pytest

from modal_model.grain.bore import Bore, StarBore
from modal_model.grain.continuum import craig_bampton, fixed_face_modes
from modal_model.grain.solid import SolidGrain, SolidSettings, solid_mesh
from modal_model.grain.solid_accuracy import converged_reduction
from tests.modal_model.calculix import fixed_interface_frequencies, reference_frequencies, station_stiffness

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
    assert (fine < 0.5 * coarse).all() and k_fine < 0.5 * k_coarse and k_fine < 1e-3


def extrapolated(values: np.ndarray, ratio: float) -> tuple[np.ndarray, np.ndarray]:
    """Richardson over three meshes refined by `ratio` each (rows): the limit and each column's order."""
    d1, d2 = values[0] - values[1], values[1] - values[2]
    order = np.log(d1 / d2) / np.log(ratio)
    return values[2] - d2 / (ratio**order - 1.0), order


def test_the_accuracy_asked_is_met_against_calculix_on_its_own_graded_mesh(tmp_path):
    """A short star grain (0.3 m: cheap for both codes) at accuracy 3e-3 (Taylor-Hood P2/P1) and 5e-4 (P3/P2):
    our torsional frequencies within each of CalculiX's extrapolated ones (the reference's own spread, from
    its observed orders 3.1-3.9, is well below: 1e-5), and our two-mesh estimate within a factor 3 of the
    difference: mode by mode for P2/P1; for P3/P2 the largest (measured 1.1e-4 and 1.9e-4), and no mode's
    below a third of its error (it assumes the star's order 4, and was 1.3 to 5 times high here)."""
    grain = SolidGrain(0.377, 0.3, GRAIN.bore_shape, 1757.0, 1.379e6, NU)
    ends = np.array([0.0, grain.length])
    runs = []
    for k, mesh in enumerate(((4, 4, 4), (6, 6, 6), (9, 9, 9))):
        folder = tmp_path / f"mesh{k}"
        folder.mkdir()
        runs.append(reference_frequencies(grain, mesh, folder, 12, NU, element="C3D20R", grading=2.0))
    reference, order = extrapolated(np.array(runs), 1.5)
    assert (order > 3.0).all()  # the graded reference converges at its elements' rate
    for asked, elements in ((3e-3, "taylor-hood"), (5e-4, "taylor-hood-3")):
        settings = SolidSettings(grain.bore_shape, NU, accuracy=asked)
        accuracy = (red := converged_reduction(grain, settings, ("a", "b"), ends, 12)).accuracy
        assert accuracy.mesh.elements == elements
        modes = accuracy.modes  # the same symmetry class and conditions: the same order of modes
        assert modes.size >= 5
        error = np.abs(red.omega[modes] / reference[modes] - 1.0)
        assert error.max() < asked
        ratio = accuracy.estimate / error
        if elements == "taylor-hood":
            assert (ratio > 1 / 3).all() and (ratio < 3).all(), ratio
        else:  # order 4 assumed where the short star converges faster: 1.3-5 times high where it is seen
            seen = error > 1e-5  # above the reference's own spread
            assert 1 / 3 < accuracy.largest / error.max() < 3 and (ratio[seen] > 1 / 3).all(), ratio
