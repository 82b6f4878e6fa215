"""celldry from Python: plant cells shrinking during drying (coupled SPH fluid and coarse-grained wall,
Rathnayaka et al., Soft Matter 2018).

Whole jobs, as on the command line, each writing the same files and returning a `Result`::

    import celldry
    r = celldry.run("apple", moisture=0.5, resolution="coarse", set={"cell.turgor_kpa": 150})
    r["steady"], r["diameter_ratio"]         # the summary, as summary.json holds it
    r.tables["history"]["mce"]               # the tables as numpy structured arrays
    r.folder                                 # where the files are

    s = celldry.series("potato", states=[1, 0.5, 0.1], resolution="coarse")
    s.tables["series"]["diameter_ratio"]
    celldry.load("results/paper")            # any result folder, with its parameters and version

How far to trust the numbers: resolution convergence, parameter sensitivity, and a fit of chosen
parameters to measured ratios (docs/convergence.md, docs/calibration.md)::

    celldry.convergence("apple", levels=["coarse", "paper", "2x"]).tables["richardson"]
    celldry.sensitivity("apple", resolution="coarse").tables["sensitivity"]["elasticity"]
    fit = celldry.calibrate("apple", "examples/data/table3_apple.csv", fit="cell.contraction_a")
    fit["fit"][0]["value"], fit["fit"][0]["sd"]

A live system, stepped from Python, its particle arrays read as numpy arrays without a copy::

    sim = celldry.Simulation("apple", resolution="coarse")
    sim.run_to_steady()
    sim.wall_positions                        # (n_wall, 3) [m], a read-only view

A configuration is a preset name, a TOML file or a dict of keys (flat, "cell.radius_um", or nested,
{"cell": {"radius_um": 75}}); `set` overrides keys of any of them. Wrong keys, types and values
raise `InputError` (a ValueError) naming the key, the value and what is allowed, as the command
line does. Quantities are SI unless a key's suffix says otherwise (radius_um, turgor_kpa).

The engine runs without the GIL, with the same threads as the command line (`threads=N`, or
OMP_NUM_THREADS); results are the same for any thread count. Ctrl-C stops a job at its next
progress report.
"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

# Idle OpenMP threads sleep rather than spin (libgomp reads this when the engine is loaded, next):
# spinning threads take the CPUs other jobs on the machine need (docs/performance.md, "Under
# load"). A policy the user has set is kept.
if "OMP_WAIT_POLICY" not in os.environ and "GOMP_SPINCOUNT" not in os.environ:
    os.environ["OMP_WAIT_POLICY"] = "passive"

from . import _celldry  # noqa: E402
from ._celldry import InputError, IoError, NumericalFailure  # noqa: E402

__version__ = _celldry.__version__


def _typed(text):
    """A `key=value` override's value as the Python value a ``set=`` dict takes."""
    if text in ("true", "false"):
        return text == "true"
    try:
        return int(text)
    except ValueError:
        return text


#: The ``set=`` values of the consistent fluid (the command line's ``--consistent-fluid``): the summed
#: density, the fluid packed into the wall at the start and again once each state's damped stage has
#: settled, the gap following h and the mirror boundary (docs/model.md 4.7). For example
#: ``celldry.series("carrot", set=celldry.CONSISTENT_FLUID)``, or with more keys
#: ``set={**celldry.CONSISTENT_FLUID, "cell.turgor_kpa": 300}``.
CONSISTENT_FLUID = {k: _typed(v) for k, v in (s.split("=", 1) for s in _celldry.CONSISTENT_FLUID)}
__all__ = ["CONSISTENT_FLUID", "InputError", "IoError", "NumericalFailure", "Result", "Simulation", "calibrate", "config", "convergence",
           "kernel_isa", "load", "paper", "plot", "presets", "run", "schema", "sensitivity", "series", "size",
           "tissue", "compress"]

RESOLUTIONS = ("paper", "coarse")


# ---- configurations ---------------------------------------------------------------------------

def _flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        if not isinstance(k, str):
            raise InputError(f"configuration key {k!r} is not a string")
        key = prefix + k
        if isinstance(v, dict):
            out.update(_flatten(v, key + "."))
        else:
            out[key] = v
    return out


def _value_text(key, v):
    """A Python value as the text of a `key=value` override."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return repr(float(v))
    if isinstance(v, str):
        return v
    raise InputError(f"{key} = {v!r} has the wrong type ({type(v).__name__}); allowed: a number, a string or a bool")


def _overrides(set):
    if set is None:
        return []
    if not isinstance(set, dict):
        raise InputError(f"set = {set!r} is not allowed; allowed: a dict of configuration keys")
    return [f"{k}={_value_text(k, v)}" for k, v in _flatten(set).items()]


def _source(cell, set):
    """(preset name or TOML file, or None for a configuration given whole as a dict; overrides)."""
    sets = _overrides(set)
    if isinstance(cell, dict):
        return None, [f"{k}={_value_text(k, v)}" for k, v in _flatten(cell).items()] + sets
    if isinstance(cell, os.PathLike):
        cell = os.fspath(cell)
    if not isinstance(cell, str):
        raise InputError(f"cell = {cell!r} is not allowed; allowed: a preset name ({', '.join(presets())}), "
                         "a TOML file or a dict of configuration keys")
    return cell, sets


def _resolution(resolution):
    if resolution not in RESOLUTIONS:
        raise InputError(f"resolution = {resolution!r} is not allowed; allowed: {', '.join(RESOLUTIONS)}")
    return resolution


def presets():
    """The preset cells (apple, potato, grape, carrot)."""
    return list(_celldry.presets())


def schema():
    """Every configuration key: unit, default, bounds and meaning (as `celldry schema --json`)."""
    return _celldry.schema()


def kernel_isa():
    """The instruction set the force kernels run on this CPU (CELLDRY_ISA chooses another)."""
    return _celldry.kernel_isa()


def config(cell, set=None):
    """The resolved configuration (every key, file units) of a preset, a TOML file or a dict."""
    name, sets = _source(cell, set)
    return _celldry.resolve(name, sets)


def size(cell, set=None, resolution="paper"):
    """Particle, bond and site counts and the memory of a running state, from the configuration alone."""
    name, sets = _source(cell, set)
    return _celldry.size(name, sets, _resolution(resolution))


# ---- results ----------------------------------------------------------------------------------

def read_table(path):
    """A celldry CSV table as a numpy structured array (one field per column, named by the header;
    "true"/"false" columns as bool, text columns as str). The '#' lines (provenance) are skipped."""
    with open(path, encoding="utf-8") as f:
        lines = [line for line in f if line.strip() and not line.startswith("#")]
    if not lines:
        raise IoError(f"{path}: no table (no header line)")
    names = lines[0].strip().split(",")
    rows = [line.rstrip("\n").split(",") for line in lines[1:]]
    for i, r in enumerate(rows):
        if len(r) != len(names):
            raise IoError(f"{path}: row {i + 1} has {len(r)} values; the header has {len(names)}")
    columns = list(zip(*rows)) if rows else [()] * len(names)
    arrays = []
    for values in columns:
        if values and all(v in ("true", "false") for v in values):
            arrays.append(np.array([v == "true" for v in values], dtype=bool))
            continue
        try:
            arrays.append(np.array([float(v) if v != "" else np.nan for v in values], dtype=float))
        except ValueError:
            arrays.append(np.array(values, dtype=str))
    dtype = [(n, a.dtype) for n, a in zip(names, arrays)]
    out = np.empty(len(rows), dtype=dtype)
    for n, a in zip(names, arrays):
        out[n] = a
    return out


def _provenance(path):
    """(version, seed, parameters) from a table's '# celldry V, seed S, parameters: {...}' line."""
    with open(path, encoding="utf-8") as f:
        for line in f:
            if not line.startswith("#"):
                break
            head, sep, js = line.partition("parameters: ")
            if sep and head.startswith("# celldry ") and ", seed " in head:
                version = head[len("# celldry "):].split(",")[0].strip()
                seed = int(head.split(", seed ")[1].split(",")[0])
                return version, seed, json.loads(js)
    return None, None, None


class Result(dict):
    """A result folder: the summary (this dict), its tables as numpy arrays (`tables`), its parts
    (`states` of a series by X/X0, `cells` of a paper folder by name and `compression` its compression
    tests by folder name, `fresh` of a dried run), and
    the folder, kind ('run', 'series', 'tissue', 'paper' or a study's), parameters, version and seed."""

    def __init__(self, folder, kind, summary, tables, parameters, version, seed):
        super().__init__(summary)
        self.folder = folder
        self.kind = kind
        self.tables = tables
        self.parameters = parameters
        self.version = version
        self.seed = seed
        self.states = {}
        self.cells = {}
        self.compression = {}
        self.fresh = None

    def __repr__(self):
        return f"<celldry.Result {self.kind} {self.folder!r}: {len(self)} summary keys, tables {sorted(self.tables)}>"


def _load_run(folder):
    path = os.path.join(folder, "summary.json")
    with open(path, encoding="utf-8") as f:
        try:
            summary = json.load(f)
        except json.JSONDecodeError as e:
            raise IoError(f"{path}:{e.lineno}: not valid JSON ({e.msg})") from None
    tables = {}
    for name in ("history", "history_fresh"):
        p = os.path.join(folder, name + ".csv")
        if os.path.exists(p):
            tables[name] = read_table(p)
    r = Result(folder, "run", summary, tables, summary.get("parameters"), summary.get("celldry_version"),
               summary.get("seed"))
    if isinstance(summary.get("fresh_state"), dict):  # a dried run: the fresh state it started from
        fresh = os.path.join(folder, "fresh")
        r.fresh = Result(fresh, "run", summary["fresh_state"], {k: v for k, v in tables.items() if k == "history_fresh"},
                         r.parameters, r.version, r.seed)
    return r


def _load_series(folder):
    path = os.path.join(folder, "series.csv")
    table = read_table(path)
    version, seed, parameters = _provenance(path)
    r = Result(folder, "series", {"cell": parameters.get("cell.name") if parameters else None,
                                  "all_steady": bool(np.all(table["steady"])) if len(table) else False},
               {"series": table}, parameters, version, seed)
    for entry in sorted(os.listdir(folder)):
        sub = os.path.join(folder, entry)
        if entry.startswith("state_") and os.path.exists(os.path.join(sub, "summary.json")):
            st = _load_run(sub)
            r.states[st["x_over_x0"]] = st
    return r


def _load_table_and_json(folder, csv_name, json_name):
    """(table, summary, version, seed, parameters) of a folder holding one table and one JSON file;
    the summary gains all_steady from the table's steady column."""
    path = os.path.join(folder, csv_name)
    table = read_table(path)
    version, seed, parameters = _provenance(path)
    summary = {}
    js = os.path.join(folder, json_name)
    if os.path.exists(js):
        with open(js, encoding="utf-8") as f:
            try:
                summary = json.load(f)
            except json.JSONDecodeError as e:
                raise IoError(f"{js}:{e.lineno}: not valid JSON ({e.msg})") from None
    summary["all_steady"] = bool(np.all(table["steady"])) if len(table) else False
    return table, summary, version, seed, parameters


def _load_tissue(folder):
    table, summary, version, seed, parameters = _load_table_and_json(folder, "tissue.csv", "tissue.json")
    tables = {"tissue": table}
    cells = os.path.join(folder, "cells.csv")
    if os.path.exists(cells):
        tables["cells"] = read_table(cells)
    return Result(folder, "tissue", summary, tables, parameters, version, seed)


def _load_compression(folder):
    table, summary, version, seed, parameters = _load_table_and_json(folder, "compression.csv", "compression.json")
    return Result(folder, "compression", summary, {"compression": table}, parameters, version, seed)


def _load_paper(folder):
    path = os.path.join(folder, "table3.csv")  # written when the states include X/X0 = 0.1
    if os.path.exists(path):
        r = Result(folder, "paper", {}, {"table3": read_table(path)}, None, *_provenance(path)[:2])
    else:
        r = Result(folder, "paper", {}, {}, None, None, None)
    for entry in sorted(os.listdir(folder)):
        sub = os.path.join(folder, entry)
        if os.path.exists(os.path.join(sub, "series.csv")):
            r.cells[entry] = _load_series(sub)
    tests = os.path.join(folder, "compression")  # paper --compress
    if os.path.isdir(tests):
        for entry in sorted(os.listdir(tests)):
            if os.path.exists(os.path.join(tests, entry, "compression.csv")):
                r.compression[entry] = _load_compression(os.path.join(tests, entry))
    r["all_steady"] = all(c["all_steady"] for c in r.cells.values())
    if r.version is None and r.cells:
        first = next(iter(r.cells.values()))
        r.version, r.seed = first.version, first.seed
    report = os.path.join(folder, "report.md")
    if os.path.exists(report):
        with open(report, encoding="utf-8") as f:
            r.report = f.read()
    return r


def load(folder):
    """A result folder of any command (run, series, tissue, paper, or a study: convergence, sensitivity,
    calibrate) with its summary, tables, parameters and provenance. Raises IoError for a folder
    that holds none."""
    folder = os.fspath(folder)
    if os.path.exists(os.path.join(folder, "table3.csv")) or os.path.exists(os.path.join(folder, "report.md")):
        return _load_paper(folder)
    if os.path.exists(os.path.join(folder, "series.csv")):
        return _load_series(folder)
    if os.path.exists(os.path.join(folder, "tissue.csv")):
        return _load_tissue(folder)
    if os.path.exists(os.path.join(folder, "compression.csv")):
        return _load_compression(folder)
    if os.path.exists(os.path.join(folder, "summary.json")):
        return _load_run(folder)
    for kind, f in (("calibration", "calibration.json"), ("convergence", "convergence.csv"),
                    ("sensitivity", "sensitivity.csv")):
        if os.path.exists(os.path.join(folder, f)):
            return _load_study(folder, kind)
    raise IoError(f"{folder}: not a celldry result folder (no summary.json, series.csv or table3.csv)")


# ---- whole jobs -------------------------------------------------------------------------------

def _out(out, prefix):
    if out is None:
        return tempfile.mkdtemp(prefix=f"celldry-{prefix}-")
    return os.fspath(out)


def run(cell, moisture=1.0, resolution="paper", set=None, out=None, threads=None, progress=None, log=None,
        dump_every=0, checkpoint_every=50000, resume=True, memory_check=True):
    """One dryness state X/X0 = `moisture` to its steady state (a dried state after the fresh state,
    in OUT/fresh), as `celldry run`. Writes OUT/summary.json, history*.csv and the final particle
    files; `out=None` writes into a new temporary folder (Result.folder). `progress(dict)` is
    called at every report (step, time_s, steps_per_s, the drifts); `log(str)` with each log line.
    Returns the loaded Result: `run(...)["steady"]`, `.tables["history"]`."""
    name, sets = _source(cell, set)
    out = _out(out, "run")
    _celldry.run(name, sets, float(moisture), _resolution(resolution), out, threads, progress, log,
                 int(dump_every), int(checkpoint_every), bool(resume), bool(memory_check))
    return _load_run(out)


def series(cell, states=(1, 0.9, 0.7, 0.5, 0.3, 0.1), resolution="paper", set=None, out=None, jobs=1,
           threads=None, progress=None, log=None, dump_every=0, checkpoint_every=50000, resume=True,
           memory_check=True):
    """The fresh state and each dried state of `states` from it, as `celldry series`. Returns the
    loaded Result: `.tables["series"]` (ratios to the fresh state), `.states[x]` (each state's)."""
    name, sets = _source(cell, set)
    out = _out(out, "series")
    _celldry.series(name, sets, [float(x) for x in states], _resolution(resolution), out, int(jobs), threads,
                    progress, log, int(dump_every), int(checkpoint_every), bool(resume), bool(memory_check))
    return _load_series(out)


def tissue(cell, cells=(2, 2, 2), states=(1, 0.9, 0.7, 0.5, 0.3, 0.1), resolution="paper", set=None, out=None,
           jobs=1, threads=None, progress=None, log=None, dump_every=0, checkpoint_every=50000, resume=True,
           memory_check=True, geometry=None):
    """A block of `cells` = (NX, NY, NZ) cells bonded by the middle lamella, dried through `states`
    together, as `celldry tissue` (the `tissue.*` keys of `schema()` in `set`; `geometry` 'voronoi'
    (the default) or 'spheres' is tissue.geometry, as `--geometry`). Returns the loaded
    Result: `.tables["tissue"]` (one row per state: volumes, porosity, the spread of the cells'
    D/D0, broken bonds, the tissue's consistency error), `.tables["cells"]` (one row per cell and
    state) and tissue.json as the summary."""
    if (not isinstance(cells, (tuple, list)) or len(cells) != 3
            or not all(isinstance(n, (int, np.integer)) and not isinstance(n, bool) for n in cells)):
        raise InputError(f"cells = {cells!r} is not allowed; allowed: three whole numbers (NX, NY, NZ)")
    name, sets = _source(cell, set)
    sets = sets + [f"tissue.cells_{a}={int(n)}" for a, n in zip("xyz", cells)]
    if geometry is not None:
        sets.append(f"tissue.geometry={geometry}")
    out = _out(out, "tissue")
    _celldry.tissue(name, sets, [float(x) for x in states], _resolution(resolution), out, int(jobs), threads,
                    progress, log, int(dump_every), int(checkpoint_every), bool(resume), bool(memory_check))
    return _load_tissue(out)


def compress(cell, moisture=1.0, strain=0.3, steps=6, drainage=None, unload=False, cells=None, speed_m_per_s=0.0,
             hold_s=0.0, resolution="paper", set=None, out=None, threads=None, progress=None, log=None,
             memory_check=True, geometry=None):
    """The compression test of `celldry compress`: the cell (or, with `cells` = (NX, NY, NZ), a tissue
    block) at X/X0 = `moisture` pressed between two frictionless plates in `steps` displacement steps
    to the nominal `strain`, each run to its steady state, `drainage` 'undrained' (the default),
    'drained' or 'timed', with `unload` back again (the `compression.*` keys of `schema()` in `set`).
    A closing speed `speed_m_per_s` or a hold `hold_s` gives the test a time in which water leaves
    through the wall (compression.permeability_m_per_pa_s), and selects 'timed' drainage unless
    `drainage` is given; `geometry` ('voronoi', the default, or 'spheres', with `cells`) is tissue.geometry.
    Returns the loaded Result: `.tables["compression"]` (one row per step: time,
    plate forces, contact areas, pressure, F = P A, the water held, the largest wall stretch) and
    compression.json as the summary."""
    name, sets = _source(cell, set)
    if drainage is None:
        drainage = "timed" if speed_m_per_s or hold_s else "undrained"
    sets = sets + [f"compression.strain={float(strain)!r}", f"compression.steps={int(steps)}",
                   f"compression.drainage={drainage}", f"compression.unload={'true' if unload else 'false'}",
                   f"compression.speed_m_per_s={float(speed_m_per_s)!r}", f"compression.hold_s={float(hold_s)!r}"]
    tissue = cells is not None
    if tissue:
        if (not isinstance(cells, (tuple, list)) or len(cells) != 3
                or not all(isinstance(n, (int, np.integer)) and not isinstance(n, bool) for n in cells)):
            raise InputError(f"cells = {cells!r} is not allowed; allowed: three whole numbers (NX, NY, NZ)")
        sets = sets + [f"tissue.cells_{a}={int(n)}" for a, n in zip("xyz", cells)]
        if geometry is not None:
            sets.append(f"tissue.geometry={geometry}")
    elif geometry is not None:
        raise InputError(f"geometry = {geometry!r} needs cells (a tissue block); allowed: cells=(NX, NY, NZ) with it")
    out = _out(out, "compress")
    _celldry.compress(name, sets, float(moisture), _resolution(resolution), out, tissue, threads, progress, log,
                      bool(memory_check))
    return _load_compression(out)


def paper(resolution="paper", set=None, states=(1, 0.9, 0.7, 0.5, 0.3, 0.1), out=None, jobs=0, threads=None,
          alternatives=True, water_loss=False, tissue=False, compress=False, progress=None, log=None, resume=True,
          checkpoint_every=50000, memory_check=True):
    """The replication of the paper (the four presets' series, Table 3, report.md), as `celldry paper`;
    `water_loss=True` also dries every cell by water loss (`--water-loss`), `tissue=True` 2x2x2 apple and
    potato tissue blocks (`--tissue`), and `compress=True` presses the apple cell from X/X0 = 1, 0.5 and 0.1
    and a fresh apple block between two plates (`--compress`), all at coarse resolution. Returns the
    loaded Result: `.tables["table3"]` (when `states` include 0.1, the state of Table 3), `.cells[name]`,
    `.compression[test]` (the tests by their folder's name), `.report`."""
    out = _out(out, "paper")
    _celldry.paper(_overrides(set), [float(x) for x in states], _resolution(resolution), out, int(jobs), threads,
                   bool(alternatives), bool(water_loss), bool(tissue), bool(compress), progress, log, bool(resume),
                   int(checkpoint_every), bool(memory_check))
    return _load_paper(out)


def _load_study(folder, kind):
    """The files of a study (convergence, sensitivity, calibrate) as a Result: its tables, and for
    a calibration the fit record of calibration.json as the summary."""
    tables, summary = {}, {}
    for name in ("convergence", "richardson", "sensitivity", "calibration"):
        p = os.path.join(folder, name + ".csv")
        if os.path.exists(p):
            tables[name] = read_table(p)
    first = os.path.join(folder, {"convergence": "convergence.csv", "sensitivity": "sensitivity.csv",
                                  "calibration": "calibration.csv"}[kind])
    version, seed, parameters = _provenance(first)
    if kind == "calibration":
        with open(os.path.join(folder, "calibration.json"), encoding="utf-8") as f:
            summary = json.load(f)
        parameters = summary.get("parameters", parameters)
    return Result(folder, kind, summary, tables, parameters, version, seed)


def convergence(cell, levels=("coarse", "paper", "2x"), states=(1, 0.1), set=None, out=None, jobs=1, threads=None,
                progress=None, log=None, resume=True):
    """The same states at several wall-particle counts, as `celldry convergence`: `levels` are counts
    or "coarse", "paper", "2x". Returns the loaded Result: `.tables["convergence"]` (a row per level
    and state) and `.tables["richardson"]` (the converged estimates)."""
    name, sets = _source(cell, set)
    out = _out(out, "convergence")
    _celldry.convergence(name, sets, [str(v) for v in levels], [float(x) for x in states], out, int(jobs), threads,
                         progress, log, bool(resume))
    return _load_study(out, "convergence")


def sensitivity(cell, keys=(), step=0.05, states=(1, 0.1), resolution="paper", set=None, out=None, jobs=0,
                threads=None, progress=None, log=None):
    """The elasticity of D/D0 and V/V0 to each key (central differences, relative `step`), as
    `celldry sensitivity`; `keys=()` takes the defaults; `jobs` series at once (0: as many as
    threads). Returns the loaded Result:
    `.tables["sensitivity"]`."""
    name, sets = _source(cell, set)
    out = _out(out, "sensitivity")
    _celldry.sensitivity(name, sets, list(keys), float(step), [float(x) for x in states], _resolution(resolution),
                         out, int(jobs), threads, progress, log)
    return _load_study(out, "sensitivity")


def calibrate(cell, data, fit, bounds=None, name="", resolution="paper", set=None, out=None, max_iterations=20,
              jobs=0, threads=None, progress=None, log=None):
    """Fits the keys `fit` to the measured ratios in the CSV file `data`, as `celldry calibrate`;
    `bounds` maps a key to (lower, upper). Returns the loaded Result: the fit record of
    calibration.json (`["fit"]`, `["chi2"]`, ...) and `.tables["calibration"]` (the residuals);
    the fitted preset is OUT/<name>.toml."""
    cell_name, sets = _source(cell, set)
    out = _out(out, "calibration")
    bound_list = [f"{k}={lo!r}:{hi!r}" for k, (lo, hi) in (bounds or {}).items()]
    _celldry.calibrate(cell_name, sets, os.fspath(data), [fit] if isinstance(fit, str) else list(fit), bound_list,
                       name, _resolution(resolution), int(max_iterations), out, int(jobs), threads, progress, log)
    return _load_study(out, "calibration")


def plot(folder, out=None, formats=("png",), jobs=None):
    """Draws the figures of a result folder (as `celldry plot`); returns their paths."""
    script = os.path.join(os.path.dirname(__file__), "_plot.py")
    args = [sys.executable, script, os.fspath(folder), "--formats", ",".join(formats)]
    if out is not None:
        args += ["--out", os.fspath(out)]
    if jobs is not None:
        args += ["--jobs", str(int(jobs))]
    done = subprocess.run(args, capture_output=True, text=True)
    if done.returncode != 0:
        raise IoError(f"plotting {folder} failed: {done.stderr.strip()}")
    return [line.strip() for line in done.stdout.splitlines() if line.strip()]


# ---- a live system ----------------------------------------------------------------------------

class Simulation(_celldry.Simulation):
    """One cell (or several, side by side) built at X/X0 = 1 and stepped from Python.

    Simulation("apple", resolution="coarse", set={...}) builds one cell at the origin;
    Simulation([("apple", None, (0, 0, 0)), ("grape", {"cell.turgor_kpa": 150}, (200, 0, 0))])
    builds cells centred at the given points [um]. The arrays (fluid_positions, wall_positions,
    fluid_density, ...) are read-only views of the engine's memory, SI units, valid while the
    Simulation lives; they change as it steps (copy them to keep a state)."""

    def __init__(self, cell, resolution="paper", set=None, threads=None):
        if isinstance(cell, list):
            specs = []
            for item in cell:
                c, s, centre = item
                name, sets = _source(c, s)
                specs.append((name, sets, tuple(float(v) for v in centre)))
        else:
            name, sets = _source(cell, set)
            specs = [(name, sets, (0.0, 0.0, 0.0))]
        super().__init__(specs, _resolution(resolution), threads)
