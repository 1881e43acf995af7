"""Torsion constants J of the PBARL/PBEAML shapes read from a stick deck.

Which formula, for each (a solver's own J may differ for the approximate ones; the deck's J, where a PBAR
gives it, is used as given):

* ``ROD`` (DIM1 = r): π r⁴ / 2, exact.
* ``TUBE`` (DIM1 = outer radius, DIM2 = inner radius): π (r_o⁴ − r_i⁴) / 2, exact.
* ``BAR`` (DIM1, DIM2 the sides): Saint-Venant's rectangle in Roark's approximation,
  J = a b³ [1/3 − 0.21 (b/a)(1 − b⁴ / (12 a⁴))] with a ≥ b (within 0.1 % of the series for any aspect).
* ``BOX`` (DIM1 = width, DIM2 = height, DIM3 = thickness of the two walls of length DIM1, DIM4 of the two
  of length DIM2): Bredt's thin-walled closed section on the wall mid-lines,
  J = 4 A_m² / ∮ ds/t with A_m = (DIM1 − DIM4)(DIM2 − DIM3).
"""

from __future__ import annotations

import math

#: shape -> number of dimensions.
SHAPES = {"ROD": 1, "TUBE": 2, "BAR": 2, "BOX": 4}


def torsion_constant(shape: str, dims: tuple[float, ...]) -> float:
    """J of `shape` with dimensions `dims` (the deck's length unit to the fourth power).

    Raises
    ------
    ValueError
        With the reason, for dimensions that give no section (the caller names the card).
    """
    if any(d <= 0.0 for d in dims if shape != "TUBE") or (shape == "TUBE" and dims[0] <= 0.0):
        raise ValueError(f"dimensions must be positive; got {dims}")
    if shape == "ROD":
        return math.pi * dims[0] ** 4 / 2.0
    if shape == "TUBE":
        outer, inner = dims
        if not 0.0 <= inner < outer:
            raise ValueError(f"a TUBE needs 0 <= DIM2 (inner radius) < DIM1 (outer); got {dims}")
        return math.pi * (outer**4 - inner**4) / 2.0
    if shape == "BAR":
        a, b = max(dims), min(dims)
        return a * b**3 * (1.0 / 3.0 - 0.21 * (b / a) * (1.0 - b**4 / (12.0 * a**4)))
    width, height, t_width, t_height = dims
    if 2.0 * t_height >= width or 2.0 * t_width >= height:
        raise ValueError(f"a BOX's walls must leave a cell: 2·DIM4 < DIM1 and 2·DIM3 < DIM2; got {dims}")
    across, up = width - t_height, height - t_width  # mid-line lengths
    return 4.0 * (across * up) ** 2 / (2.0 * across / t_width + 2.0 * up / t_height)
