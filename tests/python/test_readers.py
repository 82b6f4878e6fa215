"""celldry's particle files opened by the programs people open them with: VTK's XML readers (VTK's
own Python modules, 9.1, and ParaView's, 9.2), ParaView's pvbatch, LAMMPS's read_data and ASE's
extended-XYZ reader. Every reader is required: a missing one fails the test (scripts/setup.sh
installs them)."""
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest

import ase.io
import matplotlib.image

import vtk_checks  # noqa: E402  (beside this file; uses the VTK on sys.path)

HERE = os.path.dirname(os.path.abspath(__file__))


VTK9 = "/usr/local/lib/celldry/python3-vtk9/usr/lib/python3/dist-packages"  # scripts/setup.sh


@pytest.mark.parametrize("vtk_package, site, version", [
    ("python3-vtk9", VTK9, "9.1"),       # VTK's own Python modules, unpacked beside
    ("python3-paraview", None, "9.2"),  # ParaView's VTK, which ParaView reads the files with
])
def test_vtk_reads_the_final_state_and_the_trajectory(dried_run, vtk_package, site, version):
    env = dict(os.environ)
    if site is not None:
        assert os.path.exists(os.path.join(site, "vtk.py")), f"{vtk_package} is not unpacked in {site} (scripts/setup.sh)"
        env["PYTHONPATH"] = site + os.pathsep + env.get("PYTHONPATH", "")
    done = subprocess.run([sys.executable, os.path.join(HERE, "vtk_checks.py"), dried_run.folder],
                          capture_output=True, text=True, env=env, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    assert f"VTK {version}" in done.stdout, done.stdout


def render_with_xvfb(xvfb, pvbatch, pvd, png):
    """pvbatch render_state.py on a virtual X server of its own: Xvfb picks a free display and
    writes its number to the pipe once it accepts connections."""
    ready, write_end = os.pipe()
    server = subprocess.Popen([xvfb, "-displayfd", str(write_end), "-screen", "0", "800x600x24", "-nolisten", "tcp"],
                              pass_fds=(write_end,), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    os.close(write_end)
    try:
        with os.fdopen(ready) as f:
            display = f.readline().strip()
        assert display, "Xvfb did not start: " + server.stderr.read().decode(errors="replace")
        return subprocess.run([pvbatch, os.path.join(HERE, "render_state.py"), pvd, str(png)],
                              capture_output=True, text=True, timeout=300, env=dict(os.environ, DISPLAY=":" + display))
    finally:
        server.terminate()
        server.wait(timeout=30)


def test_paraview_renders_a_state_to_a_png_that_is_not_blank(dried_run, tmp_path):
    pvbatch, xvfb = shutil.which("pvbatch"), shutil.which("Xvfb")
    assert pvbatch, "ParaView's pvbatch is missing (Debian packages paraview, python3-paraview)"
    assert xvfb, "Xvfb is missing (Debian package xvfb)"
    png = tmp_path / "state.png"
    # Under load, pvbatch sometimes fails to open a ready Xvfb display ("bad X server
    # connection", about 1 run in 3 while CI builds beside it); that one failure, of the X
    # connection and not of the file, is tried again, on a new server, at most three times.
    for _ in range(3):
        done = render_with_xvfb(xvfb, pvbatch, os.path.join(dried_run.folder, "final.pvd"), png)
        if done.returncode == 0 or "bad X server connection" not in done.stderr + done.stdout:
            break
    assert done.returncode == 0, done.stdout + done.stderr
    image = matplotlib.image.imread(str(png))  # floats in [0, 1]
    assert image.shape[:2] == (480, 640)
    pixels = np.round(image[:, :, :3] * 255).astype(int).reshape(-1, 3)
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
    times = [t for t, _ in vtk_checks.pvd_frames(os.path.join(s.folder, "trajectory.pvd"))]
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
    pd = vtk_checks.read_vtp(os.path.join(s.folder, "final.vtp"))
    vtk_points = vtk_checks.vtk_to_numpy(pd.GetPoints().GetData())
    assert np.allclose(last.positions[:nf + nw], vtk_points, rtol=0, atol=1e-6)  # um, the same state
    final = ase.io.read(os.path.join(s.folder, "final.xyz"))
    assert np.array_equal(final.positions, last.positions)
    assert final.info["celldry_version"] == s["celldry_version"] and final.info["seed"] == s["seed"]
