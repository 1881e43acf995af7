"""CalculiX (ccx) on the solid grain's own mesh, an FE solver independent of ours: its quadratic tetrahedra
(C3D10, displacement elements) on the nodes of our isoparametric mesh, the same boundary conditions (the
bonded face clamped or turned; u·e_r = u_x = 0 on the cut planes through a cylindrical *TRANSFORM), its
own eigensolver and its own reactions."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np

from modal_model.grain.continuum import hat_functions
from modal_model.grain.solid import SolidMesh

#: C3D10's node order after the corners: the middles of edges 1-2, 2-3, 3-1, 1-4, 2-4, 3-4.
C3D10_EDGES = ((0, 1), (1, 2), (2, 0), (0, 3), (1, 3), (2, 3))


def _deck(fe: SolidMesh) -> tuple[list[str], np.ndarray, dict[str, np.ndarray]]:
    """The nodes and elements of `fe`'s mesh, node coordinates and the node sets (1-based numbers)."""
    mesh = fe.mesh
    points = mesh.doflocs  # the corners, then every edge's middle node
    n_vertices = mesh.t.max() + 1
    edge = {tuple(sorted(e)): k for k, e in enumerate(mesh.edges.T.tolist())}
    lines = ["*NODE"] + [f"{k + 1}, {x:.17g}, {y:.17g}, {z:.17g}" for k, (x, y, z) in enumerate(points.T)]
    lines.append("*ELEMENT, TYPE=C3D10, ELSET=GRAIN")
    for k, tet in enumerate(mesh.t.T):
        middles = [n_vertices + edge[tuple(sorted((tet[a], tet[b])))] for a, b in C3D10_EDGES]
        lines.append(f"{k + 1}, " + ", ".join(str(n + 1) for n in [*tet, *middles]))
    r = np.hypot(points[1], points[2])
    theta = np.arctan2(points[2], points[1])
    sets = {"BOND": np.flatnonzero(np.isclose(r, fe.grain.outer_radius, rtol=1e-9)) + 1}
    if fe.sectors > 1:
        cut = np.isclose(theta, 0.0, atol=1e-9) | np.isclose(theta, fe.half_angle, atol=1e-9)
        sets["CUT"] = np.flatnonzero(cut & ~np.isin(np.arange(points.shape[1]) + 1, sets["BOND"])) + 1
    return lines, points, sets


def _nset(name: str, nodes: np.ndarray) -> list[str]:
    out = [f"*NSET, NSET={name}"]
    out += [", ".join(map(str, nodes[k : k + 12])) for k in range(0, nodes.size, 12)]
    return out


def _material(grain, poisson_ratio: float) -> list[str]:
    g = grain.shear_modulus
    return [
        "*MATERIAL, NAME=PROPELLANT",
        "*ELASTIC",
        f"{2 * g * (1 + poisson_ratio):.17g}, {poisson_ratio:.17g}",
        "*DENSITY",
        f"{grain.density:.17g}",
        "*SOLID SECTION, ELSET=GRAIN, MATERIAL=PROPELLANT",
    ]


def _run(folder: Path, name: str, lines: list[str], timeout: float = 600.0) -> str:
    (folder / f"{name}.inp").write_text("\n".join(lines) + "\n")
    done = subprocess.run(["ccx", "-i", name], cwd=folder, capture_output=True, text=True, timeout=timeout)
    if done.returncode != 0 or "ERROR" in done.stdout:
        raise RuntimeError(f"ccx failed: {done.stdout[-2000:]}{done.stderr[-500:]}")
    return (folder / f"{name}.dat").read_text()


def _transformed(sets: dict[str, np.ndarray]) -> list[str]:
    """One cylindrical system about the x axis for every constrained node: 1 radial, 2 tangential, 3 axial."""
    nodes = np.concatenate([sets["BOND"], sets.get("CUT", np.zeros(0, dtype=int))])
    return [*_nset("TRANSFORMED", nodes), "*TRANSFORM, NSET=TRANSFORMED, TYPE=C", "0, 0, 0, 1, 0, 0"]


def _cut_conditions(sets: dict[str, np.ndarray]) -> list[str]:
    return ["*BOUNDARY", "CUT, 1, 1, 0", "CUT, 3, 3, 0"] if "CUT" in sets else []


def fixed_interface_frequencies(fe: SolidMesh, folder: Path, count: int, poisson_ratio: float) -> np.ndarray:
    """The grain's first `count` frequencies [rad/s] with the bonded face clamped (ccx *FREQUENCY)."""
    nodes, _, sets = _deck(fe)
    lines = [*nodes, *(line for name, s in sets.items() for line in _nset(name, s)), *_transformed(sets)]
    lines += _material(fe.grain, poisson_ratio)
    lines += ["*BOUNDARY", "BOND, 1, 3, 0", *_cut_conditions(sets)]
    lines += ["*STEP", "*FREQUENCY", f"{count}", "*END STEP"]
    return _frequencies(_run(folder, "frequency", lines), count)


def _frequencies(text: str, count: int) -> np.ndarray:
    """The first `count` eigenfrequencies [rad/s] of a ccx .dat file."""
    block = text.split("E I G E N V A L U E   O U T P U T")[1]
    rows = re.findall(r"^\s*(\d+)\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$", block, flags=re.M)
    return np.array([float(r[2]) for r in rows[:count]])


def station_stiffness(fe: SolidMesh, folder: Path, poisson_ratio: float) -> float:
    """The grain's static torsional stiffness [N·m/rad] between its two bonded ends: the bonded face turned
    by θ(x) = x / L (stations at 0 and L), the generalized torque at the far station, Σ N_L(x) (y f_z − z
    f_y) over ccx's bonded-node reactions, times the copies of the mesh."""
    nodes, points, sets = _deck(fe)
    length, r0 = fe.grain.length, fe.grain.outer_radius
    lines = [*nodes, *(line for name, s in sets.items() for line in _nset(name, s)), *_transformed(sets)]
    lines += _material(fe.grain, poisson_ratio)
    lines += ["*STEP", "*STATIC", "*BOUNDARY", "BOND, 1, 1, 0", "BOND, 3, 3, 0", *_cut_conditions(sets)]
    lines += [f"{n}, 2, 2, {r0 * points[0, n - 1] / length:.17g}" for n in sets["BOND"]]
    lines += ["*NODE PRINT, NSET=BOND, GLOBAL=YES", "RF", "*END STEP"]
    text = _run(folder, "static", lines)
    block = text.split("forces (fx,fy,fz)")[1]
    rows = np.array(re.findall(r"^\s*(\d+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$", block, flags=re.M), dtype=float)
    n = rows[:, 0].astype(int) - 1
    weight = hat_functions(points[0, n], np.array([0.0, length]))[:, 1]
    moment = points[1, n] * rows[:, 3] - points[2, n] * rows[:, 2]
    return float(fe.sectors * np.sum(weight * moment))


#: C3D20's nodes in a cell's (I, J, K) half-index offsets (ξ along s, η along θ, ζ along x): the corners
#: of the face ζ = −1 counterclockwise, those of ζ = +1, then the middles of edges 1-2, 2-3, 3-4, 4-1,
#: 5-6, 6-7, 7-8, 8-5, 1-5, 2-6, 3-7, 4-8 (the CalculiX manual's order).
C3D20_NODES = (
    (0, 0, 0), (2, 0, 0), (2, 2, 0), (0, 2, 0), (0, 0, 2), (2, 0, 2), (2, 2, 2), (0, 2, 2),
    (1, 0, 0), (2, 1, 0), (1, 2, 0), (0, 1, 0), (1, 0, 2), (2, 1, 2), (1, 2, 2), (0, 1, 2),
    (0, 0, 1), (2, 0, 1), (2, 2, 1), (0, 2, 1),
)  # fmt: skip


def graded(n: int, power: float) -> np.ndarray:
    """n + 1 points on [0, 1], clustered toward 0 as t^power."""
    return np.linspace(0.0, 1.0, n + 1) ** power


def hex_deck(
    grain, radial: int, angular: int, axial: int, grading: float = 1.5, element: str = "C3D20"
) -> tuple[list[str], dict]:
    """CalculiX's own mesh of a grain's half-sector (0 <= θ <= π/N, N the bore's points): 20-node
    hexahedra (C3D20) on a grid in (s, θ, x) mapped to r = r_b + s (R0 − r_b), graded toward the bore
    (s^grading) and toward the point's fillet at θ = 0 ((θ N/π)^grading), every node (the edges' middles
    too) placed on the mapped geometry: not our tetrahedra, nodes, spacing or element."""
    symmetry = grain.bore_shape.symmetry
    s = graded(radial, grading)
    theta = graded(angular, grading) * np.pi / symmetry
    x = np.linspace(0.0, grain.length, axial + 1)

    def half(points):  # values at the half-indices: the grid's points and the middles between them
        out = np.empty(2 * points.size - 1)
        out[0::2], out[1::2] = points, 0.5 * (points[:-1] + points[1:])
        return out

    si, ti, xi = (half(a) for a in (s, theta, x))
    index = np.full((si.size, ti.size, xi.size), -1)
    ii, jj, kk = np.meshgrid(np.arange(si.size), np.arange(ti.size), np.arange(xi.size), indexing="ij")
    keep = (ii % 2 + jj % 2 + kk % 2) <= 1  # corners and edges' middles (serendipity)
    index[keep] = np.arange(int(keep.sum()))
    ss, tt, xx = si[ii[keep]], ti[jj[keep]], xi[kk[keep]]
    rb = grain.bore_shape.radius_at(tt, xx)
    r = rb + ss * (grain.outer_radius - rb)
    points = np.stack([xx, r * np.cos(tt), r * np.sin(tt)])
    lines = ["*NODE"] + [f"{k + 1}, {a:.17g}, {b:.17g}, {c:.17g}" for k, (a, b, c) in enumerate(points.T)]
    lines.append(f"*ELEMENT, TYPE={element}, ELSET=GRAIN")
    offsets = np.array(C3D20_NODES)
    number = 0
    for i in range(radial):
        for j in range(angular):
            for k in range(axial):
                nodes = index[2 * i + offsets[:, 0], 2 * j + offsets[:, 1], 2 * k + offsets[:, 2]]
                number += 1  # at most 16 entries a line: the element's last five on a continuation
                lines.append(f"{number}, " + ", ".join(str(n + 1) for n in nodes[:15]) + ",")
                lines.append(", ".join(str(n + 1) for n in nodes[15:]))
    bond = index[-1][index[-1] >= 0] + 1
    cut = np.concatenate([index[:-1, 0][index[:-1, 0] >= 0], index[:-1, -1][index[:-1, -1] >= 0]]) + 1
    return lines, {"BOND": np.sort(bond), "CUT": np.sort(cut)}


def reference_frequencies(
    grain, mesh: tuple[int, int, int], folder: Path, count: int, nu: float, timeout: float = 600.0, **deck
) -> np.ndarray:
    """The grain's first `count` torsion-class frequencies [rad/s], bonded face clamped, by CalculiX on
    :func:`hex_deck`'s mesh `mesh` (radial, angular, axial elements), within `timeout` [s]."""
    nodes, sets = hex_deck(grain, *mesh, **deck)
    lines = [*nodes, *(line for name, s in sets.items() for line in _nset(name, s)), *_transformed(sets)]
    lines += _material(grain, nu)
    lines += ["*BOUNDARY", "BOND, 1, 3, 0", *_cut_conditions(sets)]
    lines += ["*STEP", "*FREQUENCY", f"{count}", "*END STEP"]
    return _frequencies(_run(folder, "reference", lines, timeout), count)
