"""Reads every ParaView file of a pbdwood run (and of a fem_reference run) with ParaView's own
readers and checks them against the run's summary.json and HDF5 series.

Run by ParaView's Python (pvbatch or pvpython), which provides paraview.simple; h5py and numpy
come from the system's Python packages:
    pvbatch check_outputs.py --scene SCENE.json --pbd PBD_DIR [--prep PREP_DIR] [--fem FEM_DIR]
Prints one line per file read and exits 1 with the failed checks listed.
"""
import argparse
import json
import os
import sys

import h5py
import numpy as np
from paraview import servermanager
from paraview import simple
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import VTK_DOUBLE, VTK_FLOAT
from vtkmodules.vtkCommonCore import VTK_LONG_LONG, VTK_LONG, VTK_ID_TYPE
from vtkmodules.vtkCommonDataModel import VTK_POLY_LINE, VTK_POLYHEDRON, VTK_VERTEX

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
    return condition


def close(a, b, tol, message):
    """|a - b| <= tol elementwise."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    ok = a.shape == b.shape and bool(np.all(np.abs(a - b) <= tol))
    return check(ok, f"{message}: {a} against {b} (tolerance {tol:g})")


def fetch(reader, time=None):
    reader.UpdatePipeline(time) if time is not None else reader.UpdatePipeline()
    return servermanager.Fetch(reader)


def point_arrays(data):
    """{name: (vtk data type, components, numpy values)} of the point data."""
    pd = data.GetPointData()
    out = {}
    for i in range(pd.GetNumberOfArrays()):
        a = pd.GetArray(i)
        out[a.GetName()] = (a.GetDataType(), a.GetNumberOfComponents(), vtk_to_numpy(a))
    return out


def in_box(points, box):
    lo, hi = np.asarray(box[0]), np.asarray(box[1])
    return np.all((points >= lo) & (points <= hi), axis=1)


def pvd_datasets(pvd):
    """(time, file) of every DataSet of a .pvd, from the XML itself."""
    import xml.etree.ElementTree as ET

    root = ET.parse(pvd).getroot()
    return [(float(d.get("timestep")), d.get("file")) for d in root.iter("DataSet")]


PBD_ARRAYS = {
    "displacement": 3,
    "velocity": 3,
    "strain_fibre_frame": 6,
    "stress_fibre_frame": 6,
    "stress_along_fibre": 1,
    "failure_index": 4,
    "critical_mode": 1,
    "inverse_mass": 1,
}


def check_pbd(scene, out):
    summary = json.load(open(os.path.join(out, "summary.json")))
    h5 = h5py.File(os.path.join(out, "series.h5"), "r")
    h5_time = h5["time"][:]
    pvd = os.path.join(out, "series.pvd")
    datasets = pvd_datasets(pvd)
    check(len(datasets) >= 2, f"{pvd}: {len(datasets)} frames")
    # Every .vtp in the directory is listed in the series.
    vtps = sorted(f for f in os.listdir(out) if f.endswith(".vtp"))
    check(vtps == sorted(f for _, f in datasets), f"{pvd}: lists {datasets}, directory has {vtps}")

    reader = simple.PVDReader(FileName=pvd)
    times = list(reader.TimestepValues)
    # The times are written with 17 significant digits: they are the run's doubles.
    close(times, [t for t, _ in datasets], 0.0, f"{pvd}: ParaView's times against the file's")
    close(times[-1], summary["end_time_s"], 0.0, f"{pvd}: last time against summary end_time_s")

    n = summary["particles"]
    loads = {h["name"]: h for h in summary["loads"] + summary["supports"]}
    regions = {r["name"]: r["box"] for r in scene["supports"] + scene["loads"]}
    for (t, name), t_pv in zip(datasets, times):
        file = os.path.join(out, name)
        # The file on its own (XML PolyData reader) and as a step of the series: the same data.
        data = fetch(simple.XMLPolyDataReader(FileName=[file]))
        via_pvd = fetch(reader, t_pv)
        print(f"pvbatch read {file}: {data.GetNumberOfPoints()} points, "
              f"{data.GetNumberOfCells()} cells, {data.GetPointData().GetNumberOfArrays()} arrays")
        check(data.GetNumberOfPoints() == n, f"{file}: {data.GetNumberOfPoints()} points, summary {n}")
        check(data.GetNumberOfVerts() == n, f"{file}: {data.GetNumberOfVerts()} vertices, want {n}")
        check(data.GetNumberOfLines() == summary["rods"],
              f"{file}: {data.GetNumberOfLines()} lines, summary rods {summary['rods']}")
        types = {data.GetCellType(c) for c in range(data.GetNumberOfCells())}
        check(types <= {VTK_VERTEX, VTK_POLY_LINE}, f"{file}: cell types {types}")
        check(data.GetPoints().GetDataType() == VTK_DOUBLE, f"{file}: points not Float64")
        arrays = point_arrays(data)
        check(sorted(arrays) == sorted(PBD_ARRAYS), f"{file}: arrays {sorted(arrays)}")
        for a, k in PBD_ARRAYS.items():
            if a in arrays:
                check(arrays[a][0] == VTK_DOUBLE and arrays[a][1] == k,
                      f"{file}: {a} has type {arrays[a][0]} and {arrays[a][1]} components")
        check(via_pvd.GetNumberOfPoints() == n, f"{pvd} at t = {t}: {via_pvd.GetNumberOfPoints()} points")
        close(vtk_to_numpy(via_pvd.GetPoints().GetData()), vtk_to_numpy(data.GetPoints().GetData()),
              0.0, f"{pvd} at t = {t}: points against {name}")
        if "displacement" not in arrays or "inverse_mass" not in arrays:
            continue

        # Handle displacements: the mean over the particles whose rest position lies in the
        # handle's box, as the solver computes it (rest = x - u, exact up to one rounding).
        x = vtk_to_numpy(data.GetPoints().GetData())
        u = arrays["displacement"][2]
        k = int(np.argmin(np.abs(h5_time - t)))
        close(h5_time[k], t, 0.0, f"{file}: time of the frame in series.h5")
        scale = max(1e-12, float(np.abs(u).max()))
        for handle, box in regions.items():
            members = in_box(x - u, box)
            check(members.any(), f"{file}: no particle in {handle}'s box")
            mean = u[members].mean(axis=0)
            close(mean, h5[f"handles/{handle}/displacement"][k], 1e-12 * scale,
                  f"{file}: mean displacement of {handle} against series.h5")
        # Clamped particles carry inverse mass 0.
        w = arrays["inverse_mass"][2]
        for s in scene["supports"]:
            if s["type"] == "clamp":
                check(np.all(w[in_box(x - u, s["box"])] == 0), f"{file}: {s['name']} not kinematic")
        check(np.all(w >= 0), f"{file}: negative inverse mass")
        if name == datasets[-1][1]:
            close(np.linalg.norm(u, axis=1).max(), summary["max_displacement_m"], 1e-15,
                  f"{file}: max |displacement| against summary max_displacement_m")
            for h, s in loads.items():
                close(u[in_box(x - u, regions[h])].mean(axis=0), s["displacement_m"], 1e-12 * scale,
                      f"{file}: mean displacement of {h} against summary.json")


VORONOI_CELL_ARRAYS = {
    "cell_id": 1,
    "volume": 1,
    "strain_fibre_frame": 6,
    "stress_fibre_frame": 6,
    "stress_along_fibre": 1,
    "failure_index": 4,
    "critical_mode": 1,
}


def cell_arrays(data):
    """{name: (vtk data type, components, numpy values)} of the cell data."""
    cd = data.GetCellData()
    out = {}
    for i in range(cd.GetNumberOfArrays()):
        a = cd.GetArray(i)
        out[a.GetName()] = (a.GetDataType(), a.GetNumberOfComponents(), vtk_to_numpy(a))
    return out


def check_voronoi_file(file, mesh, particles, spacing, paraview_volume=False):
    """One Voronoi fracture mesh file: a polyhedron per particle, its id and fields, and the
    volume ParaView computes for the cells (CellSize) against the solid's. Returns the data."""
    reader = simple.XMLUnstructuredGridReader(FileName=[file])
    data = fetch(reader)
    print(f"pvbatch read {file}: {data.GetNumberOfPoints()} points, {data.GetNumberOfCells()} "
          f"polyhedra, {data.GetCellData().GetNumberOfArrays()} cell arrays")
    check(data.GetNumberOfCells() == particles,
          f"{file}: {data.GetNumberOfCells()} cells, summary {particles} particles")
    check(mesh["cells"] == particles and mesh["closed_cells"] == particles,
          f"{file}: summary voronoi_mesh {mesh}")
    types = {data.GetCellType(c) for c in range(data.GetNumberOfCells())}
    check(types == {VTK_POLYHEDRON}, f"{file}: cell types {types}")
    check(data.GetPoints().GetDataType() == VTK_DOUBLE, f"{file}: points not Float64")
    arrays = cell_arrays(data)
    check(sorted(arrays) == sorted(VORONOI_CELL_ARRAYS), f"{file}: cell arrays {sorted(arrays)}")
    for a, k in VORONOI_CELL_ARRAYS.items():
        if a in arrays:
            check(arrays[a][1] == k, f"{file}: {a} has {arrays[a][1]} components")
    if "cell_id" in arrays:
        check(arrays["cell_id"][0] in (VTK_LONG_LONG, VTK_LONG, VTK_ID_TYPE),
              f"{file}: cell_id has type {arrays['cell_id'][0]}")
        check(np.array_equal(arrays["cell_id"][2], np.arange(particles)), f"{file}: cell_id not 0..N-1")
    if paraview_volume and "volume" in arrays:
        # ParaView's own volume of the first 200 polyhedra (CellSize, from its triangulation of
        # each cell; seen within 5e-8 of the exact volume of the lattice's cubes) against the
        # file's: the cells are closed solids to it. (All of them would take a minute.)
        first = simple.Threshold(Input=reader, Scalars=["CELLS", "cell_id"], LowerThreshold=0,
                                 UpperThreshold=199)
        size = simple.CellSize(Input=first)
        size.ComputeVolume = 1
        sized = fetch(size)
        ids = vtk_to_numpy(sized.GetCellData().GetArray("cell_id"))
        pv_volume = vtk_to_numpy(sized.GetCellData().GetArray("Volume"))
        expected = arrays["volume"][2][ids]
        check(len(ids) == min(200, particles), f"{file}: {len(ids)} cells with cell_id < 200")
        close(pv_volume, expected, 1e-6 * expected.max(),
              f"{file}: ParaView's CellSize volumes against the volume array")
    if "volume" in arrays:
        close(arrays["volume"][2].sum(), mesh["cell_volume_m3"], 1e-12 * mesh["cell_volume_m3"],
              f"{file}: volume array against summary cell_volume_m3")
    # The cells fill the solid: their volumes sum to its volume but for voro++'s tolerance. It
    # places vertices within 1e-11 m of where they belong (its config.hh), so two cells' copies of
    # a face may leave a gap or overlap that thin: over the interior faces, about 3 V / h of area,
    # the sum differs from V by at most 3e-11 m / h relative.
    close(mesh["cell_volume_m3"], mesh["solid_volume_m3"], 3e-11 / spacing * mesh["solid_volume_m3"],
          f"{file}: summary cell_volume_m3 against solid_volume_m3")
    return data


def check_voronoi_run(out, prep):
    summary = json.load(open(os.path.join(out, "summary.json")))
    mesh = summary["voronoi_mesh"]
    pvd = os.path.join(out, "voronoi.pvd")
    datasets = pvd_datasets(pvd)
    frames = pvd_datasets(os.path.join(out, "series.pvd"))
    close([t for t, _ in datasets], [t for t, _ in frames], 0.0,
          f"{pvd}: times against series.pvd's")
    vtus = sorted(f for f in os.listdir(out) if f.startswith("voronoi_") and f.endswith(".vtu"))
    check(vtus == sorted(f for _, f in datasets), f"{pvd}: lists {datasets}, directory has {vtus}")
    rest = None
    if prep:
        prep_summary = json.load(open(os.path.join(prep, "summary.json")))
        rest = check_voronoi_file(os.path.join(prep, "voronoi.vtu"), prep_summary["voronoi_mesh"],
                                  prep_summary["particles"], prep_summary["spacing_m"],
                                  paraview_volume=True)
        check(prep_summary["voronoi_mesh"] == {**mesh, "build_time_s": prep_summary["voronoi_mesh"]["build_time_s"]},
              f"{prep}: voronoi_mesh {prep_summary['voronoi_mesh']} against the run's {mesh}")
    reader = simple.PVDReader(FileName=pvd)
    for (t, name), t_pv in zip(datasets, reader.TimestepValues):
        data = check_voronoi_file(os.path.join(out, name), mesh, summary["particles"],
                                  summary["numerics"]["spacing_m"])
        via_pvd = fetch(reader, t_pv)
        check(via_pvd.GetNumberOfCells() == summary["particles"], f"{pvd} at t = {t}: cells")
        if rest is not None and t == 0.0:
            # Skinning at rest reproduces the rest mesh (to rounding of coordinates below 1 m).
            close(vtk_to_numpy(data.GetPoints().GetData()), vtk_to_numpy(rest.GetPoints().GetData()),
                  1e-15, f"{name}: the first frame's points against prep's voronoi.vtu")


def fem_arrays():
    names = {"displacement": 3}
    for n in ["sigma_LL", "sigma_RR", "sigma_TT", "sigma_RT", "sigma_LT", "sigma_LR",
              "d_ft", "d_mt", "d_ms", "eps_p_L", "eps_p_R", "eps_p_T", "failed_mode",
              "subdomain"]:
        names[n] = 1
    return names


def check_fem(scene, out):
    summary = json.load(open(os.path.join(out, "summary.json")))
    h5 = h5py.File(os.path.join(out, "curves.h5"), "r")
    h5_time = h5["time_s"][:]
    pvd = os.path.join(out, "series.pvd")
    datasets = pvd_datasets(pvd)
    check(len(datasets) == summary["load_steps"] + 1,
          f"{pvd}: {len(datasets)} steps, summary load_steps {summary['load_steps']} + the initial")
    pvtus = sorted(f for f in os.listdir(out) if f.endswith(".pvtu"))
    check(pvtus == sorted(f for _, f in datasets), f"{pvd}: lists {datasets}, directory has {pvtus}")
    reader = simple.PVDReader(FileName=pvd)
    close(list(reader.TimestepValues), h5_time, 1e-9, f"{pvd}: times against curves.h5 time_s")

    p = summary["fem"]["degree"]
    ranks = summary["ranks"]
    # deal.II writes each cell as its own patch of p^3 sub-cells over (p + 1)^3 points.
    cells, points = summary["cells"] * p**3, summary["cells"] * (p + 1) ** 3
    expected = fem_arrays()
    tip = next(l for l in summary["loads"] if l["name"] == "tip")
    tip_box = next(l["box"] for l in scene["loads"] if l["name"] == "tip")
    for (t, name), t_pv in zip(datasets, reader.TimestepValues):
        file = os.path.join(out, name)
        data = fetch(simple.XMLPartitionedUnstructuredGridReader(FileName=[file]))
        print(f"pvbatch read {file}: {data.GetNumberOfPoints()} points, "
              f"{data.GetNumberOfCells()} cells, {data.GetPointData().GetNumberOfArrays()} arrays")
        check(data.GetNumberOfCells() == cells, f"{file}: {data.GetNumberOfCells()} cells, want {cells}")
        check(data.GetNumberOfPoints() == points, f"{file}: {data.GetNumberOfPoints()} points, want {points}")
        arrays = point_arrays(data)
        check(sorted(arrays) == sorted(expected), f"{file}: arrays {sorted(arrays)}")
        for a, k in expected.items():
            if a in arrays:
                check(arrays[a][0] == VTK_FLOAT and arrays[a][1] == k,
                      f"{file}: {a} has type {arrays[a][0]} and {arrays[a][1]} components")
        via_pvd = fetch(reader, t_pv)
        check(via_pvd.GetNumberOfCells() == cells, f"{pvd} at t = {t}: {via_pvd.GetNumberOfCells()} cells")

        # The pieces, one per rank, each read on its own: its cells carry its rank as subdomain.
        stem = name[: -len(".pvtu")] + "."
        pieces = sorted(f for f in os.listdir(out) if f.startswith(stem) and f.endswith(".vtu"))
        check(len(pieces) == ranks, f"{file}: {len(pieces)} pieces for {ranks} ranks")
        total = 0
        for piece in pieces:
            part = fetch(simple.XMLUnstructuredGridReader(FileName=[os.path.join(out, piece)]))
            print(f"pvbatch read {os.path.join(out, piece)}: {part.GetNumberOfCells()} cells")
            total += part.GetNumberOfCells()
            rank = int(piece.split(".")[-2])
            sub = point_arrays(part).get("subdomain")
            check(sub is not None and np.all(sub[2] == rank), f"{piece}: subdomain is not {rank}")
        check(total == cells, f"{file}: pieces hold {total} cells, want {cells}")

        if name == datasets[-1][1] and "displacement" in arrays and p == 1:
            # Q1 on a uniform mesh whose last layer of cells holds the whole load box: the load's
            # mean displacement (the integral over the box's quadrature points / its volume) is
            # the mean over those cells of their corner values (the 2-point Gauss rule integrates
            # the trilinear field exactly). Float32 output: relative 1e-6.
            corners = vtk_to_numpy(data.GetCells().GetConnectivityArray()).reshape(-1, 8)
            x = vtk_to_numpy(data.GetPoints().GetData())[corners]
            u = arrays["displacement"][2][corners]
            loaded = in_box(x.mean(axis=1), tip_box)
            check(loaded.any(), f"{file}: no cell centre in the tip box")
            mean = u[loaded].mean(axis=(0, 1))
            close(mean, tip["displacement_m"], 1e-6 * abs(tip["displacement_m"][2]),
                  f"{file}: mean displacement of the tip cells against summary.json")


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--scene", required=True)
    parser.add_argument("--pbd", required=True)
    parser.add_argument("--prep")
    parser.add_argument("--fem")
    args = parser.parse_args()
    scene = json.load(open(args.scene))
    check_pbd(scene, args.pbd)
    if args.prep:  # the scene has pbd.voronoi_mesh: prep and run wrote the fracture mesh
        check_voronoi_run(args.pbd, args.prep)
    if args.fem:
        check_fem(scene, args.fem)
    for f in failures:
        print("FAILED:", f)
    if failures:
        sys.exit(1)
    print("all ParaView checks passed")


if __name__ == "__main__":
    main()
