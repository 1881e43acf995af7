"""NASTRAN benchmarks: the bulk data reader's cards per second and its cost against the number of grids, and
a 2,000-grid stick deck read, coupled and reduced to an FMU (cold, one process, the command line's steps).

.venv/bin/python -m benchmarks.bench_nastran
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from benchmarks.bench_propellant import best_of, machine
from modal_model.nastran.bulk import read_deck
from modal_model.nastran.stick import DeckUnits, read_stick


def stick_deck(path: Path, grids: int) -> Path:
    """A uniform stick of `grids` grids over 30 m: CONM2 at each, CBAR/PBAR between, small field."""
    lines = [
        "BEGIN BULK",
        "MAT1    1       7.e10           .3",
        "PBAR    2       1       .05     1.e-3   1.e-3   .5",
    ]
    dx = 30.0 / (grids - 1)
    for g in range(1, grids + 1):
        lines.append(f"GRID    {g:<8d}        {(g - 1) * dx:<8.5f}0.      0.              12356")
        lines.append(f"CONM2   {g:<8d}{g:<8d}        1.\n+       {200.0 / grids:<8.4f}")
        if g > 1:
            lines.append(f"CBAR    {g:<8d}2       {g - 1:<8d}{g:<8d}0.      1.      0.")
    path.write_text("\n".join([*lines, "ENDDATA"]) + "\n")
    return path


def main() -> None:
    print(machine())
    folder = Path(tempfile.mkdtemp())
    for grids in (250, 1000, 2000, 4000):
        deck = stick_deck(folder / f"stick{grids}.bdf", grids)
        cards = len(read_deck(deck).cards)
        parse = best_of(lambda deck=deck: read_deck(deck), repeat=3)
        stick = best_of(lambda deck=deck: read_stick(deck, "x", DeckUnits(1.0, 1.0)), repeat=3)
        print(
            f"{grids:5d} grids, {cards:5d} cards: tokenize {parse * 1e3:7.1f} ms "
            f"({cards / parse:9.0f} cards/s), stick {stick * 1e3:7.1f} ms ({cards / stick:9.0f} cards/s)"
        )
    deck = folder / "stick2000.bdf"
    case = folder / "case.toml"
    case.write_text(
        '[propellant]\nouter_radius = "0.5 m"\ninner_radius = "0.15 m"\nlength = "1.2 m"\n'
        'density = "1750 kg/m^3"\nshear_modulus = "1.4 MPa"\n'
        f'[vehicle]\nbdf = "{deck.name}"\nlength_unit = "m"\nmass_unit = "kg"\ninput_station = "1"\n'
        '[coupling]\nstations = ["1500"]\n[damping]\nvehicle_ratio = 0.02\n'
    )
    import subprocess
    import sys

    start = time.perf_counter()
    out = folder / "stick.fmu"
    cmd = [sys.executable, "-m", "response.cli", "fmu", str(case), "--assumption", "elastic", "-o", str(out)]
    subprocess.run([*cmd, "--vehicle-modes", "40"], check=True, capture_output=True)
    print(
        f"2,000-grid deck to an FMU, --vehicle-modes 40 (cold process): {time.perf_counter() - start:.1f} s"
    )


if __name__ == "__main__":
    main()
