"""The examples run: the turgor sweep script (two turgors, coarse) and the notebook's code cells,
executed in order as Jupyter would (no Jupyter needed), against the paper folder kept in docs/."""
import json
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")

EXAMPLES = os.path.join(os.environ["CELLDRY_SOURCE_DIR"], "examples")


def test_the_turgor_sweep_script_runs_and_writes_its_figure(tmp_path):
    done = subprocess.run([sys.executable, os.path.join(EXAMPLES, "turgor_sweep.py"), "--turgor-kpa", "100,200",
                           "--out", str(tmp_path)], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    lines = [l for l in done.stdout.splitlines() if l.startswith("turgor")]
    assert len(lines) == 2 and all("steady True" in l for l in lines)
    assert (tmp_path / "turgor_sweep.png").stat().st_size > 10000


def test_the_notebook_redraws_the_diameter_figure(tmp_path, monkeypatch):
    with open(os.path.join(EXAMPLES, "diameter_from_paper_folder.ipynb"), encoding="utf-8") as f:
        nb = json.load(f)
    # a folder with the repository's docs/ but no results/: the notebook falls back to the kept run
    monkeypatch.chdir(tmp_path)
    os.symlink(os.path.join(os.environ["CELLDRY_SOURCE_DIR"], "docs"), "docs")
    env = {}
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            exec(compile("".join(cell["source"]), "notebook", "exec"), env)
    assert os.path.basename(env["folder"]) == "paper-" + env["paper"].version  # the newest kept run, read back
    assert set(env["paper"].cells) == {"apple", "potato", "grape", "carrot"}
    assert len(env["d"]) == 4
    assert os.path.getsize("diameter_ratio.png") > 10000
