"""celldry's particle files opened by the programs people open them with: VTK's XML readers
(ParaView's), ParaView's pvbatch, LAMMPS's read_data and ASE's extended-XYZ reader. Every reader
is required: a missing one fails the test (scripts/setup.sh installs them)."""
import os
import shutil
import subprocess
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import ase.io
import vtk
from vtk.util.numpy_support import vtk_to_numpy

HERE = os.path.dirname(os.path.abspath(__file__))


def read_vtp(path):
    r = vtk.vtkXMLPolyDataReader()
    r.SetFileName(path)
    r.Update()
    if r.GetErrorCode() != 0 or r.GetOutput().GetNumberOfPoints() == 0:
        pytest.fail(f"VTK could not read {path}")
    return r.GetOutput()


def pvd_frames(path):
    """(timestep, file) of every DataSet of a .pvd collection."""
    root = ET.parse(path).getroot()
    assert root.get("type") == "Collection"
    return [(float(d.get("timestep")), os.path.join(os.path.dirname(path), d.get("file")))
            for d in root.iter("DataSet")]


def test_vtk_reads_the_final_state_with_its_counts_fields_and_time(dried_run):
    s = dried_run
    pd = read_vtp(os.path.join(s.folder, "final.vtp"))
    nf, nw = s["n_fluid"], s["n_wall"]
    assert pd.GetNumberOfPoints() == nf + nw
    assert pd.GetNumberOfVerts() == nf
    assert pd.GetNumberOfPolys() == 2 * nw - 4  # a closed triangulated sphere
    point_data = pd.GetPointData()
    names = {point_data.GetArrayName(i) for i in range(point_data.GetNumberOfArrays())}
    assert {"id", "kind", "cell_id", "velocity", "density", "pressure", "mass"} <= names
    kind = vtk_to_numpy(point_data.GetArray("kind"))
    assert (kind[:nf] == 0).all() and (kind[nf:] == 1).all()
    assert (vtk_to_numpy(point_data.GetArray("cell_id")) == 0).all()
    rho = vtk_to_numpy(point_data.GetArray("density"))[:nf]
    assert rho.min() == pytest.approx(s["fluid_density_min_kg_m3"], rel=1e-8)
    assert rho.max() == pytest.approx(s["fluid_density_max_kg_m3"], rel=1e-8)
    mass = vtk_to_numpy(point_data.GetArray("mass"))[:nf]
    assert mass.sum() == pytest.approx(s["fluid_mass_kg"], rel=1e-7)
    time = pd.GetFieldData().GetArray("TimeValue").GetValue(0)
    assert time == pytest.approx(s["simulated_time_s"], rel=1e-8)
    points = vtk_to_numpy(pd.GetPoints().GetData()) * 1e-6  # um -> m
    radius = np.linalg.norm(points[nf:] - points[nf:].mean(axis=0), axis=1).mean()
    assert radius == pytest.approx(s["radius_m"], rel=1e-3)
    (t, file), = pvd_frames(os.path.join(s.folder, "final.pvd"))
    assert t == pytest.approx(s["simulated_time_s"], rel=1e-8) and os.path.basename(file) == "final.vtp"


def test_vtk_reads_every_frame_of_the_trajectory_at_its_time(dried_run):
    s = dried_run
    frames = pvd_frames(os.path.join(s.folder, "trajectory.pvd"))
    assert len(frames) == s["steps"] // 500 + 1  # --dump-every 500, from step 0 to the last
    times = [t for t, _ in frames]
    assert times[0] == 0.0 and np.all(np.diff(times) > 0)
    assert times[-1] == pytest.approx(s["simulated_time_s"], rel=1e-8)
    for t, file in frames:
        pd = read_vtp(file)
        assert pd.GetNumberOfPoints() == s["n_fluid"] + s["n_wall"]
        assert pd.GetFieldData().GetArray("TimeValue").GetValue(0) == pytest.approx(t, rel=1e-8)


def test_paraview_renders_a_state_to_a_png_that_is_not_blank(dried_run, tmp_path):
    pvbatch, xvfb = shutil.which("pvbatch"), shutil.which("xvfb-run")
    assert pvbatch, "ParaView's pvbatch is missing (Debian packages paraview, python3-paraview)"
    assert xvfb, "xvfb-run is missing (Debian package xvfb)"
    png = tmp_path / "state.png"
    done = subprocess.run([xvfb, "-a", pvbatch, os.path.join(HERE, "render_state.py"),
                           os.path.join(dried_run.folder, "final.pvd"), str(png)],
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    r = vtk.vtkPNGReader()
    r.SetFileName(str(png))
    r.Update()
    image = r.GetOutput()
    w, h, _ = image.GetDimensions()
    assert (w, h) == (640, 480)
    pixels = vtk_to_numpy(image.GetPointData().GetScalars())[:, :3].astype(int)
    background = (pixels == 255).all(axis=1)
    drawn = 1.0 - background.mean()
    assert 0.05 < drawn < 0.95, f"{100 * drawn:.1f}% of the pixels drawn"
    assert len({tuple(p) for p in pixels[~background][::50]}) > 10  # shaded, not one flat colour


def test_lammps_reads_the_data_file_with_its_atoms_bonds_and_molecules(dried_run, tmp_path):
    lmp = shutil.which("lmp")
    assert lmp, "LAMMPS's lmp is missing (Debian package lammps)"
    s = dried_run
    n_sites = 3 * s["n_wall"] - 6  # a virtual site per bond
    script = tmp_path / "in.read"
    script.write_text(
        "units micro\natom_style bond\nboundary f f f\n"
        f"read_data {os.path.join(s.folder, 'final.data')}\n"
        "group fluid type 1\ngroup wall type 2\ngroup sites type 3\n"
        "variable na equal atoms\nvariable nb equal bonds\n"
        "variable nf equal count(fluid)\nvariable nw equal count(wall)\nvariable ns equal count(sites)\n"
        "compute mol all property/atom mol\ncompute molmax all reduce max c_mol\n"
        "thermo_style custom step c_molmax\nrun 0 post no\n"
        'print "celldry-check ${na} ${nb} ${nf} ${nw} ${ns}"\n')
    done = subprocess.run([lmp, "-in", str(script), "-log", str(tmp_path / "log.lammps"), "-echo", "none"],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    line = next(l for l in done.stdout.splitlines() if l.startswith("celldry-check"))
    counts = [int(float(v)) for v in line.split()[1:]]
    assert counts == [s["n_fluid"] + s["n_wall"] + n_sites, n_sites, s["n_fluid"], s["n_wall"], n_sites]


def test_ase_reads_the_trajectory_frame_by_frame(dried_run):
    s = dried_run
    frames = ase.io.read(os.path.join(s.folder, "trajectory.xyz"), index=":")
    times = [t for t, _ in pvd_frames(os.path.join(s.folder, "trajectory.pvd"))]
    assert len(frames) == len(times)
    nf, nw = s["n_fluid"], s["n_wall"]
    n = nf + nw + 3 * nw - 6
    for atoms, t in zip(frames, times):
        assert len(atoms) == n
        assert atoms.info["Time"] == pytest.approx(t, rel=1e-8)
    last = frames[-1]
    # the element-like label: fluid H, wall C, virtual site X; OVITO's names in `type`
    assert list(np.unique(last.numbers)) == [0, 1, 6]
    assert list(last.arrays["type"][[0, nf, nf + nw]]) == ["fluid", "wall", "virtual"]
    assert (last.numbers[:nf] == 1).all() and (last.numbers[nf:nf + nw] == 6).all()
    assert (last.arrays["cell_id"] == 0).all()
    assert last.arrays["id"][0] == 1 and last.arrays["id"][-1] == n
    pd = read_vtp(os.path.join(s.folder, "final.vtp"))
    vtk_points = vtk_to_numpy(pd.GetPoints().GetData())
    assert np.allclose(last.positions[:nf + nw], vtk_points, rtol=0, atol=1e-6)  # um, the same state
    final = ase.io.read(os.path.join(s.folder, "final.xyz"))
    assert np.array_equal(final.positions, last.positions)
    assert final.info["celldry_version"] == s["celldry_version"] and final.info["seed"] == s["seed"]
