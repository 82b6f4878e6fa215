"""The Python module: configurations and their errors, whole jobs, loading result folders, the live
Simulation (its numpy views, the GIL, its errors) and the callbacks."""
import json
import os
import threading
import time

import numpy as np
import pytest

import celldry


# ---- configurations ---------------------------------------------------------------------------

def test_a_preset_resolves_to_every_key_with_file_units():
    c = celldry.config("apple")
    assert c["cell.name"] == "apple"
    assert c["cell.radius_um"] == pytest.approx(75.0)
    assert {k["key"] for k in celldry.schema()} == set(c)  # every key of the schema, no other


def test_overrides_nested_and_flat_dicts_and_a_whole_dict_configuration_agree():
    flat = celldry.config("apple", set={"cell.turgor_kpa": 150, "cell.osmotic_potential_kpa": -150,
                                        "numerics.sph_precision": "single"})
    nested = celldry.config("apple", set={"cell": {"turgor_kpa": 150.0, "osmotic_potential_kpa": -150},
                                          "numerics": {"sph_precision": "single"}})
    assert flat == nested
    assert flat["cell.turgor_kpa"] == pytest.approx(150.0)
    # a configuration given whole as a dict: the resolved apple fed back gives the apple
    whole = celldry.config(celldry.config("apple"))
    assert whole == celldry.config("apple")


def test_a_toml_file_is_a_configuration(tmp_path):
    text = open(os.path.join(os.environ["CELLDRY_SOURCE_DIR"], "presets", "apple.toml"), encoding="utf-8").read()
    path = tmp_path / "mine.toml"
    path.write_text(text)
    assert celldry.config(path) == celldry.config("apple")


@pytest.mark.parametrize("overrides, words", [
    ({"cell.radius_uu": 3}, ["cell.radius_uu", "did you mean 'cell.radius_um'"]),
    ({"cell.radius_um": "big"}, ["cell.radius_um", "'big'", "allowed"]),
    ({"cell.radius_um": -3}, ["cell.radius_um", "-3", "allowed: a number > 0"]),
    ({"cell.radius_um": [1, 2]}, ["cell.radius_um", "wrong type"]),
    ({"numerics.sph_precision": "half"}, ["numerics.sph_precision", "half", "single"]),
    ({"cell.turgor_kpa": 1e5}, ["cell.turgor_kpa", "limit pressure"]),
])
def test_bad_values_raise_input_error_naming_the_key_the_value_and_what_is_allowed(overrides, words):
    with pytest.raises(celldry.InputError) as e:
        celldry.config("apple", set=overrides)
    for w in words:
        assert w in str(e.value)
    assert isinstance(e.value, ValueError)


def test_bad_sources_and_arguments_raise_input_error():
    with pytest.raises(celldry.InputError, match="bogus"):
        celldry.config({"cell": {"radius_um": 70}, "bogus": 1})
    with pytest.raises(celldry.InputError, match="no-such-cell"):
        celldry.config("no-such-cell")
    with pytest.raises(celldry.InputError, match="allowed: a preset name"):
        celldry.config(42)
    with pytest.raises(celldry.InputError, match="resolution"):
        celldry.size("apple", resolution="fine")
    with pytest.raises(celldry.InputError, match="threads = 0"):
        celldry.run("apple", resolution="coarse", threads=0)
    with pytest.raises(celldry.InputError, match="moisture|X/X0"):
        celldry.run("apple", moisture=1.5, resolution="coarse")
    with pytest.raises(celldry.InputError, match="dump_every"):
        celldry.run("apple", resolution="coarse", dump_every=-1)
    with pytest.raises(celldry.InputError, match="checkpoint_every"):
        celldry.run("apple", resolution="coarse", checkpoint_every=7)


def test_size_is_counted_from_the_configuration_alone():
    s = celldry.size("apple")
    assert s["n_wall"] == 2067 and s["n_bonds"] == 3 * 2067 - 6 and s["n_triangles"] == 2 * 2067 - 4
    t0 = time.perf_counter()
    big = celldry.size("apple", set={"cell.n_fluid": 100_000_000, "cell.n_wall": 100_000_000})
    assert time.perf_counter() - t0 < 5.0  # counted, not built
    assert big["n_bonds"] == 3 * 100_000_000 - 6
    assert big["bytes_per_state"] > 1e10


def test_presets_and_kernel_isa():
    assert set(celldry.presets()) >= {"apple", "potato", "grape", "carrot"}
    assert celldry.kernel_isa() in ("baseline", "avx2", "avx512")


# ---- whole jobs and loading -------------------------------------------------------------------

def test_the_consistent_fluid_is_a_list_of_set_values_that_resolves():
    # the same values as the command line's --consistent-fluid (docs/model.md 4.7)
    assert celldry.CONSISTENT_FLUID["procedure.fluid_repack_iterations"] == 300
    c = celldry.config("carrot", set=celldry.CONSISTENT_FLUID)
    assert c["fluid.density_method"] == "summation"
    assert c["procedure.fluid_repack_iterations"] == 300
    assert c["coupling.gap_follows_smoothing"] is True
    # the re-packing is refused under the continuity density, naming the key
    with pytest.raises(celldry.InputError, match="procedure.fluid_repack_iterations"):
        celldry.config("carrot", set={"procedure.fluid_repack_iterations": 300})


def test_run_returns_its_summary_tables_and_provenance(dried_run):
    r = dried_run
    assert r.kind == "run" and r["steady"] is True
    assert r["x_over_x0"] == 0.5
    assert r.version == celldry.__version__ and r.seed == r.parameters["seed"] == 1
    h = r.tables["history"]
    assert h["step"][-1] == r["steps"]
    assert np.all(np.diff(h["step"]) > 0)
    assert r.fresh is not None and r.fresh["steady"] is True and r.fresh["x_over_x0"] == 1.0
    assert r["diameter_ratio"] < 1.0  # dried: smaller than fresh
    assert r.parameters["cell.name"] == "apple"


def test_a_loaded_run_equals_the_returned_one(dried_run):
    again = celldry.load(dried_run.folder)
    assert dict(again) == dict(dried_run)
    assert again.parameters == dried_run.parameters
    assert np.array_equal(again.tables["history"], dried_run.tables["history"])


def test_series_returns_its_table_and_its_states(coarse_series):
    s = coarse_series
    t = s.tables["series"]
    assert list(t["x_over_x0"]) == [1.0, 0.5]
    assert t["steady"].dtype == bool and t["steady"].all()
    assert t["diameter_ratio"][0] == pytest.approx(1.0)
    assert set(s.states) == {1.0, 0.5}
    assert s.states[0.5]["diameter_ratio"] == pytest.approx(t["diameter_ratio"][1], rel=1e-6)
    assert s.version == celldry.__version__ and s.parameters["cell.name"] == "potato"
    loaded = celldry.load(s.folder)
    assert loaded.kind == "series" and np.array_equal(loaded.tables["series"], t)


def test_the_same_bits_for_one_and_two_threads(tmp_path):
    a = celldry.run("grape", resolution="coarse", out=tmp_path / "t1", threads=1)
    b = celldry.run("grape", resolution="coarse", out=tmp_path / "t2", threads=2)
    assert a["steps"] == b["steps"]
    assert (tmp_path / "t1" / "final.xyz").read_bytes() == (tmp_path / "t2" / "final.xyz").read_bytes()


def test_paper_and_its_figures(tmp_path):
    p = celldry.paper(resolution="coarse", states=[1, 0.1], out=tmp_path / "paper", alternatives=False, threads=1,
                      jobs=1)
    assert p.kind == "paper" and p["all_steady"]
    assert set(p.cells) == {"apple", "potato", "grape", "carrot"}
    t3 = p.tables["table3"]
    assert sorted(set(t3["cell"])) == ["apple", "carrot", "grape", "potato"]
    assert np.all(np.isfinite(t3["model"]))
    assert "## Table 3" in p.report
    assert p.version == celldry.__version__
    loaded = celldry.load(p.folder)
    assert np.array_equal(loaded.tables["table3"], t3) and set(loaded.cells) == set(p.cells)
    figures = celldry.plot(p.folder)
    assert figures, "plot drew nothing"
    for f in figures:
        assert os.path.getsize(f) > 1000, f


def test_the_studies_from_python(tmp_path):
    """convergence, sensitivity and calibrate write the command line's files and load them."""
    c = celldry.convergence("apple", levels=[150, 300], states=[1, 0.1], out=tmp_path / "conv", threads=1)
    assert c.kind == "convergence"
    rows = c.tables["convergence"]
    assert list(rows["n_wall"]) == [150, 150, 300, 300] and np.all(rows["steady"])
    assert "richardson" in c.tables
    s = celldry.sensitivity("apple", keys=["cell.contraction_a"], resolution="coarse", out=tmp_path / "sens", threads=1)
    t = s.tables["sensitivity"]
    assert set(t["quantity"]) == {"diameter_ratio", "volume_ratio"}
    assert np.all(t["elasticity"] < 0)  # a stronger contraction shrinks the cell
    # synthetic data from the coarse series at a = 0.15, fitted from a = 0.2
    made = celldry.series("apple", states=[1, 0.1], resolution="coarse", set={"cell.contraction_a": 0.15},
                          out=tmp_path / "made", threads=1)
    d = made.tables["series"]
    data = tmp_path / "data.csv"
    data.write_text("# made by the model at a = 0.15\nx_over_x0,diameter_ratio,area_ratio\n"
                    f"0.1,{d['diameter_ratio'][1]},{d['area_ratio'][1]}\n")
    fit = celldry.calibrate("apple", data, fit="cell.contraction_a", bounds={"cell.contraction_a": (0.1, 0.3)},
                            resolution="coarse", out=tmp_path / "cal", threads=1)
    assert fit.kind == "calibration"
    assert fit["fit"][0]["value"] == pytest.approx(0.15, rel=0.01)
    assert len(fit.tables["calibration"]) == 2
    assert celldry.load(fit.folder)["fit"] == fit["fit"]
    assert celldry.config(tmp_path / "cal" / "apple-fitted.toml")["cell.contraction_a"] == pytest.approx(
        fit["fit"][0]["value"])
    with pytest.raises(celldry.InputError, match="is not a configuration key"):
        celldry.calibrate("apple", data, fit="cell.nothing", out=tmp_path / "bad")


def test_a_tissue_from_python(tmp_path):
    """celldry.tissue runs the block `cells` asks for and loads its tables; bad cells are refused."""
    t = celldry.tissue("apple", cells=(2, 1, 1), states=[1, 0.1], resolution="coarse", out=tmp_path / "t", threads=1)
    assert t.kind == "tissue" and t["all_steady"] and t["cells"] == 2
    rows = t.tables["tissue"]
    assert list(rows["x_over_x0"]) == [1, 0.1]
    assert rows["lamella_bonds"][0] > 0 and np.all(rows["interpenetrating_wall_particles"] == 0)
    assert len(t.tables["cells"]) == 4
    assert t.parameters["tissue.cells_x"] == 2 and t.seed == 1
    assert celldry.load(t.folder).tables["tissue"]["porosity"][1] == pytest.approx(rows["porosity"][1])
    with pytest.raises(celldry.InputError, match="three whole numbers"):
        celldry.tissue("apple", cells=(2, 2), out=tmp_path / "bad")
    with pytest.raises(celldry.InputError, match="tissue.lattice"):
        celldry.tissue("apple", set={"tissue.lattice": "square"}, out=tmp_path / "bad")
    with pytest.raises(celldry.InputError, match="tissue.geometry"):
        celldry.tissue("apple", geometry="cubes", out=tmp_path / "bad")
    with pytest.raises(celldry.InputError, match="tissue.lattice = hexagonal is not allowed with tissue.geometry = voronoi"):
        celldry.tissue("apple", geometry="voronoi", set={"tissue.lattice": "hexagonal"}, out=tmp_path / "bad")
    with pytest.raises(celldry.InputError, match="needs cells"):
        celldry.compress("apple", geometry="voronoi", out=tmp_path / "bad")


def test_a_compression_from_python(tmp_path):
    """celldry.compress runs the test and loads its table; a bad drainage is refused."""
    c = celldry.compress("apple", strain=0.05, steps=1, drainage="drained", resolution="coarse", out=tmp_path / "c",
                         threads=1)
    assert c.kind == "compression" and c["all_steady"] and c["drainage"] == "drained"
    rows = c.tables["compression"]
    assert list(rows["phase"]) == ["start", "load"] and rows["strain"][1] == pytest.approx(0.05)
    assert rows["force_n"][1] > 0 and rows["force_lower_n"][1] == pytest.approx(rows["force_upper_n"][1], rel=1e-3)
    assert c.parameters["compression.drainage"] == "drained" and c.seed == 1
    assert celldry.load(c.folder).tables["compression"]["force_n"][1] == pytest.approx(rows["force_n"][1])
    with pytest.raises(celldry.InputError, match="compression.drainage"):
        celldry.compress("apple", drainage="sideways", resolution="coarse", out=tmp_path / "bad")
    # a hold selects timed drainage, and is refused with a drainage limit
    with pytest.raises(celldry.InputError, match="compression.hold_s = 60 is not allowed with compression.drainage = drained"):
        celldry.compress("apple", hold_s=60, drainage="drained", resolution="coarse", out=tmp_path / "bad")
    with pytest.raises(celldry.InputError, match="compression.permeability_m_per_pa_s = 0"):
        celldry.compress("apple", hold_s=60, resolution="coarse", out=tmp_path / "bad",
                         set={"compression.permeability_m_per_pa_s": 0})


def test_loading_a_folder_that_is_not_a_result_raises_io_error(tmp_path):
    with pytest.raises(celldry.IoError, match="not a celldry result folder"):
        celldry.load(tmp_path)
    (tmp_path / "summary.json").write_text("{ broken")
    with pytest.raises(celldry.IoError, match="summary.json:1"):
        celldry.load(tmp_path)


def test_read_table_refuses_a_ragged_table(tmp_path):
    bad = tmp_path / "t.csv"
    bad.write_text("# celldry\na,b\n1,2\n3\n")
    with pytest.raises(celldry.IoError, match="row 2 has 1 values"):
        celldry.read_table(bad)


# ---- callbacks --------------------------------------------------------------------------------

def test_progress_and_log_callbacks_are_called(tmp_path):
    reports, lines = [], []
    r = celldry.run("carrot", resolution="coarse", out=tmp_path, threads=1, progress=reports.append, log=lines.append)
    assert r["steady"]
    assert reports, "no progress report"
    last = reports[-1]
    assert {"label", "step", "max_steps", "time_s", "steps_per_s", "volume_drift", "radius_drift"} <= set(last)
    assert last["step"] == r["steps"]  # the last report is the end of the state
    assert lines and any("steady" in line for line in lines)


class Stop(Exception):
    pass


@pytest.mark.parametrize("jobs", [1, 2])
def test_an_exception_in_the_progress_callback_stops_the_job_and_reaches_the_caller(tmp_path, jobs):
    def progress(_):
        raise Stop("stopped by the callback")

    with pytest.raises(Stop, match="stopped by the callback"):
        celldry.series("grape", states=[1, 0.5], resolution="coarse", out=tmp_path, jobs=jobs, threads=1,
                       progress=progress)


# ---- the live simulation ----------------------------------------------------------------------

@pytest.fixture(scope="module")
def sim():
    return celldry.Simulation("apple", resolution="coarse", threads=1)


def test_simulation_arrays_have_the_counts_and_shapes(sim):
    n = celldry.size("apple", resolution="coarse")
    assert sim.fluid_positions.shape == (n["n_fluid"], 3)
    assert sim.wall_positions.shape == (n["n_wall"], 3)
    assert sim.triangles.shape == (n["n_triangles"], 3) and sim.bonds.shape == (n["n_bonds"], 2)
    assert sim.fluid_density.shape == sim.fluid_mass.shape == sim.fluid_pressure.shape == (n["n_fluid"],)
    assert sim.triangles.min() == 0 and sim.triangles.max() == n["n_wall"] - 1
    assert np.all(sim.fluid_cell == 0) and np.all(sim.wall_cell == 0)
    c = sim.cells[0]
    assert c["name"] == "apple" and c["fluid"] == (0, n["n_fluid"]) and c["wall"] == (0, n["n_wall"])


def test_simulation_views_are_read_only_and_share_the_engines_memory(sim):
    a, b = sim.wall_positions, sim.wall_positions
    assert np.shares_memory(a, b)  # two reads, one memory: no copy
    assert not a.flags.writeable
    with pytest.raises(ValueError):
        a[0, 0] = 1.0
    before = a.copy()
    sim.step(20)
    assert not np.array_equal(a, before)  # the view follows the state
    assert sim.step_count == 20 and sim.time == pytest.approx(20 * sim.dt)


def test_particles_holds_every_particle_with_its_kind(sim):
    p = sim.particles()
    nf, nw = len(sim.fluid_positions), len(sim.wall_positions)
    assert p["position_m"].shape == (nf + nw, 3)
    assert np.array_equal(p["position_m"][:nf], sim.fluid_positions)
    assert np.array_equal(p["position_m"][nf:], sim.wall_positions)
    assert np.array_equal(p["kind"], np.r_[np.zeros(nf, int), np.ones(nw, int)])
    assert np.array_equal(p["density_kg_m3"][:nf], sim.fluid_density) and np.isnan(p["density_kg_m3"][nf:]).all()
    assert np.allclose(p["pressure_pa"][:nf], sim.fluid_pressure)


def test_a_fresh_then_dried_state_from_python_matches_the_run(tmp_path, dried_run):
    s = celldry.Simulation("apple", resolution="coarse", threads=1)
    with pytest.raises(celldry.InputError, match="record_fresh_reference"):
        s.set_moisture(0.5)
    fresh = s.run_to_steady()
    assert fresh["steady"] and fresh["steps"] == dried_run.fresh["steps"]
    s.record_fresh_reference()
    s.set_moisture(0.5)
    dried = s.run_to_steady()
    assert dried["steady"] and dried["steps"] == dried_run["steps"]
    m = s.measure()[0]
    assert m["mce"] == pytest.approx(dried_run["mce"], abs=1e-12)
    assert m["radius_m"] == pytest.approx(dried_run["radius_m"], rel=1e-12)
    assert s.health()["ok"]
    s.write(str(tmp_path))
    assert (tmp_path / "final.xyz").read_bytes() == open(os.path.join(dried_run.folder, "final.xyz"), "rb").read()


def test_two_cells_side_by_side(tmp_path):
    s = celldry.Simulation([("apple", None, (0, 0, 0)), ("grape", {"cell.turgor_kpa": 150, "cell.osmotic_potential_kpa": -150}, (400, 0, 0))],
                           resolution="coarse", threads=1)
    assert s.n_cells == 2 and [c["name"] for c in s.cells] == ["apple", "grape"]
    assert s.cells[1]["parameters"]["cell.turgor_kpa"] == pytest.approx(150)
    f0, f1 = s.cells[1]["fluid"]
    assert np.all(s.fluid_cell[f0:f1] == 1)
    assert s.wall_positions[s.wall_cell == 1][:, 0].mean() == pytest.approx(400e-6, abs=2e-6)
    s.step(10)
    assert len(s.measure()) == 2
    s.write(str(tmp_path))
    molecules = set()
    with open(tmp_path / "final.data") as f:
        section = None
        for line in f:
            if line.startswith("Atoms"):
                section = "atoms"
            elif line.strip() in ("Velocities", "Bonds"):
                section = None
            elif section and line.strip():
                molecules.add(int(line.split()[1]))
    assert molecules == {1, 2}  # the molecule is the cell + 1


def test_stepping_releases_the_gil_and_refuses_a_second_thread(sim):
    done = threading.Event()
    errors = []

    def stepper():
        try:
            sim.step(400)
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)
        done.set()

    t = threading.Thread(target=stepper)
    t.start()
    ticks, refused = 0, None
    while not done.is_set():
        ticks += 1  # Python runs meanwhile only if the step released the GIL
        if refused is None and ticks > 10:
            try:
                sim.step(1)
                refused = False
            except RuntimeError as e:
                refused = "another thread" in str(e)
        time.sleep(0.001)
    t.join()
    assert not errors
    assert ticks > 10, f"the main thread ran {ticks} times while the engine stepped"
    assert refused is True


def test_more_threads_than_cpus_warn():
    cpus = len(os.sched_getaffinity(0))
    with pytest.warns(RuntimeWarning, match=f"{cpus + 1} threads on the {cpus} CPU"):
        celldry.Simulation("apple", resolution="coarse", threads=cpus + 1)


def test_simulation_argument_errors(sim):
    with pytest.raises(celldry.InputError, match="n = -1"):
        sim.step(-1)
    with pytest.raises(celldry.InputError, match="X/X0"):
        sim.set_moisture(0.0)
    with pytest.raises(celldry.InputError, match="cell.n_wall"):
        celldry.Simulation("apple", resolution="coarse", set={"cell.n_wall": 1})


def test_result_summaries_are_json_as_written(dried_run):
    with open(os.path.join(dried_run.folder, "summary.json")) as f:
        assert json.load(f) == dict(dried_run)


def test_ctrl_c_stops_a_running_job_with_keyboard_interrupt(tmp_path):
    import signal
    import subprocess
    import sys
    code = ("import celldry, sys\n"
            "try:\n"
            f"    celldry.run('apple', moisture=0.5, out={str(tmp_path)!r}, threads=1, progress=lambda p: print('report', flush=True))\n"
            "except KeyboardInterrupt:\n"
            "    print('interrupted', flush=True); sys.exit(3)\n")
    job = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert job.stdout.readline().strip() == "report"  # the state is running
    job.send_signal(signal.SIGINT)
    out, err = job.communicate(timeout=60)
    assert job.returncode == 3 and "interrupted" in out, err
    assert not (tmp_path / "summary.json").exists()  # no result written for a stopped run
