"""The torsion stick read from hand-written decks (not by our writer), checked against MYSTRAN's SOL 103 on
the same deck, or on an equivalent one where MYSTRAN lacks the card, and against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import linalg

from modal_model import InputError
from modal_model.nastran.stick import DeckUnits, read_stick
from tests.nastran_tools import mystran_frequencies, write_deck

SI = DeckUnits(1.0, 1.0)
#: Four grids on x in the three field formats, inertias, and springs at both ends: the element under test
#: goes between grids 2 and 3.
BASE = """
GRID    1               0.      0.      0.              12356
GRID*   2                               1.2             0.
*       0.                              12356
GRID,3,,2.7,0.,0.,,12356
GRID    4               4.      0.      0.              12356
CONM2   11      1               2.
+       30.
CONM2   12      2               1.      0.      .5      .2
+       12.     0.      9.      0.      0.      9.
CONM2,13,3,,1.,,,,,
,20.
CONM2   14      4               1.
+       8.
CELAS2  21      3.e5    1       4       2       4
CELAS1  22      23      3       4       4       4
PELAS,23,2.e5,,,24,1.e3
MAT1    31      7.e10           .3
MAT1    32              2.6e10
"""


def frequencies(vehicle) -> np.ndarray:
    omega2 = linalg.eigh(vehicle.stiffness_matrix(), vehicle.mass_matrix(), eigvals_only=True)
    return np.sqrt(np.clip(omega2, 0.0, None)) / (2.0 * math.pi)


def check_against_mystran(tmp_path, bulk: str, reference_bulk: str | None = None, **read):
    deck = write_deck(tmp_path / "stick.bdf", bulk, 12)
    ours = frequencies(read_stick(deck, read.get("axis", "x"), SI).vehicle)
    if reference_bulk is not None:
        deck = write_deck(tmp_path / "reference.bdf", reference_bulk, 12)
    theirs = mystran_frequencies(deck)
    assert theirs.size == ours.size
    assert abs(theirs[0]) < 1e-6 * ours[-1]  # the rigid roll
    np.testing.assert_allclose(ours[1:], theirs[1:], rtol=1e-6)
    return ours


ELEMENTS = {
    "CBAR/PBAR": "CBAR    41      42      2       3       0.      1.      0.\nPBAR    42      31      .01     1.e-5   1.e-5   2.e-5",
    "CROD/PROD": "CROD    41      42      2       3\nPROD    42      32      .01     3.e-5",
    "CONROD": "CONROD  41      2       3       32      .01     3.e-5",
    "PBARL ROD": "CBAR    41      42      2       3       0.      1.      0.\nPBARL   42      32              ROD\n+       .05",
    "PBARL TUBE": "CBAR    41      42      2       3       0.      1.      0.\nPBARL   42      32              TUBE\n+       .05     .04",
    "PBARL BAR": "CBAR    41      42      2       3       0.      1.      0.\nPBARL   42      32              BAR\n+       .08     .03",
    "PBARL BOX": "CBAR    41      42      2       3       0.      1.      0.\nPBARL   42      32              BOX\n+       .1      .1      .01     .01",
    "RBE2": "RBE2    41      2       4       3",
    "CELAS2 both ends": "CELAS2  41      5.e4    2       4       3       4",
}


@pytest.mark.parametrize("element", ELEMENTS)
def test_each_element_as_mystran_reads_it(tmp_path, element):
    check_against_mystran(tmp_path, BASE + ELEMENTS[element])


def test_a_tube_equals_a_rod_with_its_closed_form_j(tmp_path):
    """MYSTRAN has no CTUBE: the same deck with a PROD of J = π (D⁴ − d⁴) / 32."""
    j = math.pi * (0.1**4 - 0.08**4) / 32.0
    check_against_mystran(
        tmp_path,
        BASE + "CTUBE   41      42      2       3\nPTUBE   42      32      .1      .01",
        BASE + f"CROD    41      42      2       3\nPROD,42,32,.01,{j:.9E}",
    )


def test_a_beam_equals_a_bar(tmp_path):
    """MYSTRAN refuses a PBEAM without its stress-recovery lines: its reference is the same section as PBAR."""
    beam = "CBEAM   41      42      2       3       0.      1.      0.\n"
    beam += (
        "PBEAM   42      31      .01     1.e-5   1.e-5   0.      2.e-5\n+       0.      0.      0.      0."
    )
    check_against_mystran(tmp_path, BASE + beam, BASE + ELEMENTS["CBAR/PBAR"])


def test_pbeaml_equals_pbarl(tmp_path):
    beam = "CBEAM   41      42      2       3       0.      1.      0.\nPBEAML  42      32              TUBE\n+       .05     .04"
    bar = "CBAR    41      42      2       3       0.      1.      0.\nPBARL   42      32              TUBE\n+       .05     .04"
    check_against_mystran(tmp_path, BASE + beam, BASE + bar)


def test_scalar_masses_and_dampers(tmp_path):
    """CMASS1/2 on the roll add to the station (MYSTRAN drops them on a grid's rotation: its reference is
    the same deck with the inertia in CONM2); dampers are read, not in SOL 103."""
    extra = "CMASS2  51      4.      2       4\nCMASS1  52      53      3       4\nPMASS   53      6.\n"
    extra += ELEMENTS["CELAS2 both ends"] + "\n"
    extra += "CDAMP2  54      10.     2       4       3       4\nCDAMP1  55      56      1       4       2       4\n"
    extra += "PDAMP   56      5.\n"
    reference = BASE.replace("+       12.     0.", "+       16.     0.").replace(",20.", ",26.")
    reference += ELEMENTS["CELAS2 both ends"]
    check_against_mystran(tmp_path, BASE + extra, reference)
    stick = read_stick(write_deck(tmp_path / "s.bdf", BASE + extra, 12), "x", SI)
    assert sorted(d.coefficient for d in stick.vehicle.dampers) == [5.0, 10.0]


def test_a_grid_in_a_rotated_frame(tmp_path):
    """A grid placed through a translated, rotated CORD2R (MYSTRAN on the same deck)."""
    bulk = BASE.replace(
        "GRID    4               4.      0.      0.", "GRID    4       5       1.      0.      0."
    )
    bulk += "CORD2R  5               3.      0.      0.      3.      1.      0.\n+       4.      0.      0.\n"
    check_against_mystran(tmp_path, bulk + ELEMENTS["CELAS2 both ends"])
    vehicle = read_stick(
        write_deck(tmp_path / "s.bdf", bulk + ELEMENTS["CELAS2 both ends"], 4), "x", SI
    ).vehicle
    assert vehicle.positions[vehicle.index["4"]] == pytest.approx(4.0)


def test_a_scalar_point_is_a_station(tmp_path):
    """A scalar point on a spring to a grid's roll (component blank or MYSTRAN's 1): a two-inertia system,
    ω² = k (1/J1 + 1/J2) (MYSTRAN 18 aborts on this deck)."""
    bulk = "GRID    1               0.\nCONM2   2       1               1.\n+       4.\nSPOINT  60\n"
    bulk += "CELAS2  3       4.e4    60      1       1       4\nCMASS2  4       3.      60\n"
    vehicle = read_stick(write_deck(tmp_path / "s.bdf", bulk, 2), "x", SI).vehicle
    assert vehicle.names == ["1", "60"]
    assert frequencies(vehicle)[1] == pytest.approx(
        math.sqrt(4e4 * (1 / 4 + 1 / 3)) / (2 * math.pi), rel=1e-13
    )


def test_conm2_roll_inertia_has_its_offset_and_its_frame(tmp_path):
    """I about the axis = the tensor rotated from CID, plus m·d² of the perpendicular offset (closed form)."""
    bulk = "GRID    1               0.\nGRID    2               1.\nCELAS2  3       1.      1       4       2       4\n"
    bulk += "CORD2R  7               0.      0.      0.      1.      0.      0.\n+       0.      1.      0.\n"
    bulk += (
        "CONM2   4       1               2.      .5      .3      .4\n+       1.\n"  # offset: d² = .3² + .4²
    )
    bulk += "CONM2   5       2       7       2.\n+       3.      0.      5.      0.      0.      7.\n"
    vehicle = read_stick(write_deck(tmp_path / "s.bdf", bulk, 2), "x", SI).vehicle
    assert vehicle.inertias[0] == pytest.approx(1.0 + 2.0 * 0.25, rel=1e-14)
    assert vehicle.inertias[1] == pytest.approx(7.0, rel=1e-14)  # CID 7's z is basic x


def test_rbe2_joins_grids_and_massless_grids_condense(tmp_path):
    """Two springs through a grid without inertia act as one in series (closed form); RBE2 one station."""
    bulk = "GRID    1               0.\nGRID    2               1.\nGRID    3               2.\nGRID    4               3.\n"
    bulk += "CONM2   5       1               1.\n+       2.\nCONM2   6       4               1.\n+       3.\n"
    bulk += "CONM2   7       3               1.\n+       1.\nRBE2    8       4       4       3\n"
    bulk += "CELAS2  9       100.    1       4       2       4\nCELAS2  10      300.    2       4       3       4\n"
    stick = read_stick(write_deck(tmp_path / "s.bdf", bulk, 4), "x", SI)
    assert stick.vehicle.names == ["1", "4"]
    assert stick.condensed == ("2",) and stick.merged == {"4": ("3",)}
    assert stick.vehicle.springs[0].stiffness == pytest.approx(75.0, rel=1e-13)
    assert stick.vehicle.inertias[1] == pytest.approx(4.0)


def test_the_deck_units_scale_to_si(tmp_path):
    bulk = "GRID    1               0.\nGRID    2               10.\nCELAS2  3       100.    1       4       2       4\n"
    bulk += "CONM2   4       1               1.\n+       2.\nCONM2   5       2               1.\n+       3.\n"
    inch, slinch = 0.0254, 4.4482216152605 / 0.0254  # lbf·s²/in in kg
    stick = read_stick(write_deck(tmp_path / "s.bdf", bulk, 2), "x", DeckUnits(inch, slinch * inch**2))
    v = stick.vehicle
    assert v.positions[1] == pytest.approx(0.254)
    assert v.inertias[0] == pytest.approx(2.0 * 4.4482216152605 * 0.0254, rel=1e-12)  # lbf·in·s²
    assert v.springs[0].stiffness == pytest.approx(100.0 * 4.4482216152605 * 0.0254, rel=1e-12)  # lbf·in/rad


def test_other_axes_and_ignored_cards(tmp_path):
    bulk = "GRID    1               0.      0.      0.\nGRID    2               0.      0.      2.\n"
    bulk += "CELAS2  3       100.    1       6       2       6\nCELAS2  4       100.    1       1       2       1\n"
    bulk += "CONM2   5       1               1.\n+       2.      0.      2.      0.      0.      5.\n"
    bulk += "CONM2   6       2               1.\n+       2.      0.      2.      0.      0.      5.\n"
    bulk += "FORCE   7       1               1.      1.      0.      0.\nCQUAD4  8       9       20      21      22      23\n"
    bulk += (
        "CROD    10      11      1       2\nPROD    11      12      .01\nMAT1    12      7.e10           .3\n"
    )
    stick = read_stick(write_deck(tmp_path / "s.bdf", bulk, 2), "z", SI)
    assert stick.ignored["CROD (no torsion constant or CR)"] == 1  # an axial rod: no roll stiffness
    assert stick.vehicle.inertias.tolist() == [5.0, 5.0]
    assert len(stick.vehicle.springs) == 1  # the translational spring has no roll content
    assert stick.ignored["FORCE"] == 1 and stick.ignored["CQUAD4"] == 1
    assert stick.ignored["CELAS2 (not on the roll)"] == 1  # counted, never dropped silently
    assert any("ignored" in line and "FORCE" in line for line in stick.summary())


BAD = {
    "unknown card": ("CFOO    1       2\n", r"CFOO 1 \(s.bdf:\d+\): unknown card CFOO"),
    "CBUSH": ("CBUSH   41      42      2       3\n", r"CBUSH 41 .*bushing"),
    "coupled inertia": (
        "CONM2   41      2               1.\n+       1.      .5      1.\n",
        r"CONM2 41 .*couples roll with another axis",
    ),
    "bar across the axis": (
        "GRID    9               1.2     1.      0.\nCBAR    41      42      2       9       0.      0.      1.\n"
        "PBAR    42      31      .01     1.e-5   1.e-5   2.e-5\n",
        r"CBAR 41 .*not along the x axis",
    ),
    "missing property": ("CROD    41      99      2       3\n", r"CROD 41 .*property PROD 99 is not defined"),
    "missing material": (
        "CONROD  41      2       3       99      .01     3.e-5\n",
        r"MAT1 99 is not defined",
    ),
    "zero length": (
        "GRID    9               1.2\nCONROD  41      2       9       32      .01     3.e-5\n",
        r"CONROD 41 .*zero length",
    ),
    "duplicate id": ("GRID    2               5.\n", r"GRID 2 .*duplicate GRID id 2"),
    "spring to ground": ("CELAS2  41      5.      2       4\n", r"CELAS2 41 .*to ground"),
    "spring to another DOF": ("CELAS2  41      5.      2       4       3       1\n", r"couples the roll"),
    "structural damping": ("CELAS2  41      5.      2       4       3       4       .02\n", r"GE"),
    "grounded roll": ("SPC1    1       4       3\n", r"SPC1 1 .*grounds the roll of 3"),
    "pin flag": (
        "CBAR    41      42      2       3       0.      1.      0.\n+       4\n"
        "PBAR    42      31      .01     1.e-5   1.e-5   2.e-5\n",
        r"pin flag",
    ),
    "shell on the stick": (
        "CQUAD4  41      42      1       2       3       4\n",
        r"CQUAD4 41 .*grid 1 of the torsion stick",
    ),
}


@pytest.mark.parametrize("case", BAD)
def test_bad_decks_name_the_card_its_id_and_where(tmp_path, case):
    extra, message = BAD[case]
    deck = write_deck(tmp_path / "s.bdf", BASE + extra, 4)
    with pytest.raises(InputError, match=message):
        read_stick(deck, "x", SI)
