"""Opens a celldry run folder's VTK files with the VTK on sys.path and checks them against its
summary.json: final.vtp (counts, fields, time, radius), final.pvd, and every frame of
trajectory.pvd (written with dump_every = 500). Prints the VTK version; exits non-zero with the
failed check. Run by test_readers.py with VTK's own Python modules and with ParaView's.

    python3 vtk_checks.py RUN_FOLDER"""
import json
import math
import os
import sys
import xml.etree.ElementTree as ET

import numpy as np
import vtk
from vtk.util.numpy_support import vtk_to_numpy


def close(a, b, rel):
    return math.isclose(a, b, rel_tol=rel, abs_tol=0.0)


def read_vtp(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    assert r.GetErrorCode() == 0 and r.GetOutput().GetNumberOfPoints() > 0, f"VTK could not read {path}"
    return r.GetOutput()


def pvd_frames(path):
    """(timestep, file) of every DataSet of a .pvd collection."""
    root = ET.parse(path).getroot()
    assert root.get("type") == "Collection", path
    return [(float(d.get("timestep")), os.path.join(os.path.dirname(path), d.get("file"))) for d in root.iter("DataSet")]


def check_final(folder, s):
    pd = read_vtp(os.path.join(folder, "final.vtp"))
    nf, nw = s["n_fluid"], s["n_wall"]
    assert pd.GetNumberOfPoints() == nf + nw, pd.GetNumberOfPoints()
    assert pd.GetNumberOfVerts() == nf
    assert pd.GetNumberOfPolys() == 2 * nw - 4  # a closed triangulated sphere
    point_data = pd.GetPointData()
    names = {point_data.GetArrayName(i) for i in range(point_data.GetNumberOfArrays())}
    assert {"id", "kind", "cell_id", "velocity", "density", "pressure", "mass"} <= names, names
    kind = vtk_to_numpy(point_data.GetArray("kind"))
    assert (kind[:nf] == 0).all() and (kind[nf:] == 1).all()
    assert (vtk_to_numpy(point_data.GetArray("cell_id")) == 0).all()
    rho = vtk_to_numpy(point_data.GetArray("density"))[:nf]
    assert close(rho.min(), s["fluid_density_min_kg_m3"], 1e-8) and close(rho.max(), s["fluid_density_max_kg_m3"], 1e-8)
    mass = vtk_to_numpy(point_data.GetArray("mass"))[:nf]
    assert close(mass.sum(), s["fluid_mass_kg"], 1e-7), (mass.sum(), s["fluid_mass_kg"])
    time = pd.GetFieldData().GetArray("TimeValue").GetValue(0)
    assert close(time, s["simulated_time_s"], 1e-8), (time, s["simulated_time_s"])
    points = vtk_to_numpy(pd.GetPoints().GetData()) * 1e-6  # um -> m
    radius = np.linalg.norm(points[nf:] - points[nf:].mean(axis=0), axis=1).mean()
    assert close(radius, s["radius_m"], 1e-3), (radius, s["radius_m"])
    (t, file), = pvd_frames(os.path.join(folder, "final.pvd"))
    assert close(t, s["simulated_time_s"], 1e-8) and os.path.basename(file) == "final.vtp"


def check_trajectory(folder, s):
    frames = pvd_frames(os.path.join(folder, "trajectory.pvd"))
    assert len(frames) == s["steps"] // 500 + 1, len(frames)  # dump_every 500, from step 0 to the last
    times = [t for t, _ in frames]
    assert times[0] == 0.0 and np.all(np.diff(times) > 0)
    assert close(times[-1], s["simulated_time_s"], 1e-8)
    for t, file in frames:
        pd = read_vtp(file)
        assert pd.GetNumberOfPoints() == s["n_fluid"] + s["n_wall"]
        assert close(pd.GetFieldData().GetArray("TimeValue").GetValue(0), t, 1e-8)


if __name__ == "__main__":
    folder = sys.argv[1]
    with open(os.path.join(folder, "summary.json"), encoding="utf-8") as f:
        summary = json.load(f)
    check_final(folder, summary)
    check_trajectory(folder, summary)
    print(f"VTK {vtk.vtkVersion.GetVTKVersion()} from {os.path.dirname(vtk.__file__)}: every check passed")
