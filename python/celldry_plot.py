#!/usr/bin/env python3
"""Figures from a celldry output folder, without re-running anything.

Usage: celldry_plot.py DIR [--out FIGDIR] [--formats png,svg] [--jobs N]

DIR is the output of `celldry paper` (DIR/<cell>/series.csv, DIR/table3.csv), of `celldry series`
(DIR/series.csv) or of `celldry run` (DIR/history.csv). Figures go to FIGDIR (default DIR/figures):
  <cell>_ratios.*       A/A0, D/D0, P/P0, R/R0 against X/X0 (the paper's Fig. 8/10/12/14 layout),
                        the paper's Table 3 point at X/X0 = 0.1 marked; failed states shown as missing
  diameter_all_cells.*  D/D0 against X/X0 for every cell in DIR
  <cell>_states_3d.*    every dryness state side by side, 3-D view (wall green, fluid blue; Fig. 4)
  <cell>_states_section.*  the same, half the cell cut away (side view of the section; Fig. 5)
  <cell>_convergence.*  kinetic energy, volume and MCE against simulated time for every state
DIR may also be the output of a study, which gets its own figures instead:
  <cell>_resolution.*   `celldry convergence`: D/D0, V/V0 and MCE against the wall spacing, the
                        Richardson estimates marked
  <cell>_tornado.*      `celldry sensitivity`: the elasticity of D/D0 and V/V0 per key, largest first
  <cell>_calibration.*  `celldry calibrate`: the measured ratios (with their uncertainties) against the
                        fitted model's curve
  resolution_all_cells.*  a folder of several cells' convergence folders: D/D0 and V/V0 of every cell
                        against the wall spacing, each relative to its finest level
Needs Debian's python3-matplotlib and python3-numpy.
"""
import argparse
import csv
import json
import math
import multiprocessing
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# The paper's Table 3 (Rathnayaka et al., Soft Matter 2018) at X/X0 = 0.1.
TABLE3 = {
    "apple": {"area_ratio": 0.81, "diameter_ratio": 0.90, "perimeter_ratio": 0.90, "roundness_ratio": 1.0},
    "potato": {"area_ratio": 0.86, "diameter_ratio": 0.93, "perimeter_ratio": 0.93, "roundness_ratio": 1.0},
    "grape": {"area_ratio": 0.77, "diameter_ratio": 0.88, "perimeter_ratio": 0.88, "roundness_ratio": 1.0},
    "carrot": {"area_ratio": 0.45, "diameter_ratio": 0.67, "perimeter_ratio": 0.67, "roundness_ratio": 1.0},
}
QUANTITIES = [("area_ratio", "A/A0"), ("diameter_ratio", "D/D0"), ("perimeter_ratio", "P/P0"), ("roundness_ratio", "R/R0")]
WALL_GREEN, FLUID_BLUE = "#2e8b3d", "#2c6fbb"


def read_csv(path):
    with open(path, newline="") as f:
        rows = [line for line in f if line.strip() and not line.startswith("#")]
    return list(csv.DictReader(rows))


def num(text):
    try:
        v = float(text)
    except (TypeError, ValueError):
        return math.nan
    return v


def xyz_columns(header):
    """(type column, first position column) from an extended XYZ header's Properties= (the
    particle type is `type`, or `species` in files of celldry before 0.5.0)."""
    props = None
    for token in header.split():
        if token.startswith("Properties="):
            props = token[len("Properties="):].split(":")
    if props is None:
        return 0, 1  # plain XYZ: name x y z
    col, cols = 0, {}
    for name, _, count in zip(props[0::3], props[1::3], props[2::3]):
        cols[name] = col
        col += int(count)
    return cols.get("type", cols.get("species", 0)), cols.get("pos", 1)


def last_frame(path):
    """(header, particle lines) of the last frame of an XYZ file."""
    with open(path) as f:
        lines = f.read().splitlines()
    i, frame, header = 0, [], ""
    while i < len(lines):
        n = int(lines[i].split()[0])
        header = lines[i + 1]
        frame = lines[i + 2:i + 2 + n]
        i += 2 + n
    return header, frame


def read_xyz_cells(path):
    """Last frame of an extended XYZ file: dict particle type -> ((N, 3) positions in um, (N,) cell
    ids; all 0 in a file without a cell_id column)."""
    header, frame = last_frame(path)
    kind, pos = xyz_columns(header)
    cell_col = pos - 1 if ":cell_id:" in header else None  # cell_id comes just before pos
    out = {}
    for line in frame:
        p = line.split()
        points, cells = out.setdefault(p[kind], ([], []))
        points.append((float(p[pos]), float(p[pos + 1]), float(p[pos + 2])))
        cells.append(int(p[cell_col]) if cell_col is not None else 0)
    return {k: (np.array(v[0]), np.array(v[1])) for k, v in out.items()}


def read_xyz(path):
    """Last frame of an extended XYZ file: dict particle type -> (N, 3) positions in um."""
    return {k: v[0] for k, v in read_xyz_cells(path).items()}


def save(fig, figdir, name, formats):
    paths = []
    for fmt in formats:
        path = os.path.join(figdir, f"{name}.{fmt}")
        tmp = path + ".tmp." + fmt
        fig.savefig(tmp, dpi=150, bbox_inches="tight", format=fmt)
        os.replace(tmp, path)  # atomic: no half-written figure
        paths.append(path)
    plt.close(fig)
    return paths


def find_series(root):
    """[(cell, folder)] of the series folders under root (root itself, or root/<cell>)."""
    found = []
    if os.path.isfile(os.path.join(root, "series.csv")):
        found.append((cell_name(os.path.join(root, "series.csv"), os.path.basename(os.path.abspath(root))), root))
    for name in sorted(os.listdir(root)):
        sub = os.path.join(root, name)
        if os.path.isfile(os.path.join(sub, "series.csv")):
            found.append((cell_name(os.path.join(sub, "series.csv"), name), sub))
    order = {c: i for i, c in enumerate(TABLE3)}
    return sorted(found, key=lambda cf: order.get(cf[0], 99))


def cell_name(series_csv, fallback):
    with open(series_csv) as f:
        first = f.readline()
    if "cell " in first:
        return first.split("cell ", 1)[1].split(";")[0].strip()
    return fallback


def plot_ratios(cell, rows, figdir, formats):
    x = np.array([num(r["x_over_x0"]) for r in rows])
    failed = np.array([r.get("steady") != "true" for r in rows])
    fig, axes = plt.subplots(2, 2, figsize=(8, 6.5), sharex=True)
    for ax, (key, label) in zip(axes.flat, QUANTITIES):
        y = np.array([num(r[key]) for r in rows])
        spread = np.array([num(r.get(key + "_spread")) for r in rows])
        ok = ~failed & np.isfinite(y)
        order = np.argsort(x)
        ax.plot(x[order], np.where(ok, y, np.nan)[order], "o-", color=WALL_GREEN, label="celldry")
        if np.isfinite(spread).any():
            ax.errorbar(x[ok], y[ok], yerr=0.5 * spread[ok], fmt="none", ecolor=WALL_GREEN, capsize=3)
        for xf in x[failed]:
            ax.axvline(xf, color="0.6", ls=":", lw=1)
            ax.annotate("failed", (xf, 0.02), xycoords=("data", "axes fraction"), rotation=90, fontsize=7, color="0.4")
        if cell in TABLE3:
            ax.plot([0.1], [TABLE3[cell][key]], "s", color="crimson", label="paper, Table 3")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        lo, hi = ax.get_ylim()
        if hi - lo < 0.1:  # keep small wiggles from looking like large changes
            mid = 0.5 * (lo + hi)
            ax.set_ylim(mid - 0.05, mid + 0.05)
    for ax in axes[1]:
        ax.set_xlabel("moisture X/X0")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(f"{cell}: shape ratios against moisture (mean of 3 views; bars: half the spread)")
    return save(fig, figdir, f"{cell}_ratios", formats)


def plot_all_diameters(series, figdir, formats):
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for cell, rows in series:
        x = np.array([num(r["x_over_x0"]) for r in rows])
        y = np.array([num(r["diameter_ratio"]) if r.get("steady") == "true" else math.nan for r in rows])
        order = np.argsort(x)
        line, = ax.plot(x[order], y[order], "o-", label=cell)
        if cell in TABLE3:
            ax.plot([0.1], [TABLE3[cell]["diameter_ratio"]], "s", mfc="none", color=line.get_color())
    ax.set_xlabel("moisture X/X0")
    ax.set_ylabel("D/D0")
    ax.grid(alpha=0.3)
    ax.legend(title="open squares: paper, Table 3", fontsize=8, title_fontsize=8)
    return save(fig, figdir, "diameter_all_cells", formats)


def state_folders(folder):
    out = []
    for name in os.listdir(folder):
        if name.startswith("state_") and os.path.isdir(os.path.join(folder, name)):
            try:
                out.append((float(name[len("state_"):]), os.path.join(folder, name)))
            except ValueError:
                pass
    return sorted(out, reverse=True)


def plot_states(cell, folder, figdir, formats):
    states = [(x, d) for x, d in state_folders(folder) if os.path.isfile(os.path.join(d, "final.xyz"))]
    if not states:
        return []
    paths = []
    frames = [(x, read_xyz(os.path.join(d, "final.xyz"))) for x, d in states]
    lim = max(np.abs(f["wall"]).max() for _, f in frames if "wall" in f) * 1.05
    # 3-D views
    fig = plt.figure(figsize=(3.2 * len(frames), 3.4))
    for k, (x, f) in enumerate(frames):
        ax = fig.add_subplot(1, len(frames), k + 1, projection="3d")
        c = f["wall"].mean(axis=0)
        if "fluid" in f:
            p = f["fluid"] - c
            ax.scatter(p[:, 0], p[:, 1], p[:, 2], s=1, color=FLUID_BLUE, alpha=0.3, depthshade=False)
        w = f["wall"] - c
        ax.scatter(w[:, 0], w[:, 1], w[:, 2], s=2, color=WALL_GREEN, alpha=0.8)
        ax.set_xlim(-lim, lim); ax.set_ylim(-lim, lim); ax.set_zlim(-lim, lim)
        ax.set_box_aspect((1, 1, 1))
        ax.set_title(f"X/X0 = {x:g}", fontsize=9)
        ax.set_axis_off()
    fig.suptitle(f"{cell}: wall (green) and fluid (blue) at every dryness state")
    paths += save(fig, figdir, f"{cell}_states_3d", formats)
    # sections: the half y > centre cut away, seen along -y
    fig, axes = plt.subplots(1, len(frames), figsize=(2.8 * len(frames), 3.0), squeeze=False)
    for ax, (x, f) in zip(axes[0], frames):
        c = f["wall"].mean(axis=0)
        pts, colors, sizes = [], [], []
        for kind, color, size in (("fluid", FLUID_BLUE, 4), ("wall", WALL_GREEN, 6)):
            if kind in f:
                p = f[kind] - c
                p = p[p[:, 1] <= 0]
                pts.append(p)
                colors += [color] * len(p)
                sizes += [size] * len(p)
        p = np.concatenate(pts)
        order = np.argsort(p[:, 1])  # far side first, the cut plane (y = 0) on top
        ax.scatter(p[order, 0], p[order, 2], s=np.array(sizes)[order], c=np.array(colors)[order], alpha=0.8,
                   linewidths=0)
        ax.set_xlim(-lim, lim); ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_title(f"X/X0 = {x:g}", fontsize=9)
        ax.set_xlabel("x [um]")
    axes[0][0].set_ylabel("z [um]")
    fig.suptitle(f"{cell}: section (half the cell cut away, y > 0 removed)")
    paths += save(fig, figdir, f"{cell}_states_section", formats)
    return paths


def plot_convergence(cell, folder, figdir, formats):
    states = [(x, d) for x, d in state_folders(folder) if os.path.isfile(os.path.join(d, "history.csv"))]
    if not states and os.path.isfile(os.path.join(folder, "history.csv")):
        states = [(math.nan, folder)]
    if not states:
        return []
    fig, axes = plt.subplots(3, 1, figsize=(7, 8), sharex=True)
    for x, d in states:
        rows = read_csv(os.path.join(d, "history.csv"))
        t = np.array([num(r["time_s"]) for r in rows]) * 1e6
        label = f"X/X0 = {x:g}" if math.isfinite(x) else "state"
        axes[0].semilogy(t, np.maximum([num(r["kinetic_energy_j"]) for r in rows], 1e-40), label=label)
        axes[1].plot(t, np.array([num(r["volume_m3"]) for r in rows]) * 1e18, label=label)
        axes[2].plot(t, np.array([num(r["mce"]) for r in rows]) * 100, label=label)
    axes[0].set_ylabel("kinetic energy [J]")
    axes[1].set_ylabel("volume [um^3]")
    axes[2].set_ylabel("MCE [%]")
    axes[2].set_ylim(-5, 5)
    axes[2].set_xlabel("simulated time in the state [us]")
    for ax in axes:
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=3)
    fig.suptitle(f"{cell}: convergence to the steady state")
    return save(fig, figdir, f"{cell}_convergence", formats)


def comment_cell(path, fallback):
    """The cell a study's CSV is of (its first comment line names it: '..., cell NAME ...')."""
    with open(path) as f:
        first = f.readline()
    if ", cell " in first:
        return first.split(", cell ", 1)[1].split(None, 1)[0].rstrip(";,")
    return fallback


def plot_resolution(folder, figdir, formats):
    path = os.path.join(folder, "convergence.csv")
    cell = comment_cell(path, "cell")
    rows = read_csv(path)
    est = read_csv(os.path.join(folder, "richardson.csv")) if os.path.isfile(os.path.join(folder, "richardson.csv")) else []
    states = sorted({num(r["x_over_x0"]) for r in rows if num(r["x_over_x0"]) < 1})
    panels = [("diameter_ratio", "D/D0"), ("volume_ratio", "V/V0"), ("mce", "MCE [%]")]
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.8))
    for ax, (key, label) in zip(axes, panels):
        scale = 100.0 if key == "mce" else 1.0
        for x in (states if key != "mce" else [1.0] + states):
            sel = [r for r in rows if num(r["x_over_x0"]) == x]
            h = np.array([num(r["relative_spacing"]) for r in sel])
            y = np.array([num(r[key]) * scale if r["steady"] == "true" else math.nan for r in sel])
            line, = ax.plot(h, y, "o-", label=f"X/X0 = {x:g}")
            for e in est:
                if num(e["x_over_x0"]) == x and e["quantity"] == key and e["estimate"]:
                    ax.plot([0], [num(e["estimate"]) * scale], "*", ms=11, color=line.get_color(),
                            label=f"Richardson, order {num(e['order']):.2f}")
        ax.set_xlabel("wall spacing / paper's")
        ax.set_ylabel(label)
        ax.set_xlim(left=0)
        ax.axvline(1.0, color="0.7", lw=0.8, ls=":")
        ax.legend(fontsize=7)
    fig.suptitle(f"{cell}: resolution convergence (paper's resolution at 1)")
    fig.tight_layout()
    return save(fig, figdir, f"{cell}_resolution", formats)


def plot_tornado(folder, figdir, formats):
    path = os.path.join(folder, "sensitivity.csv")
    cell = comment_cell(path, "cell")
    rows = read_csv(path)
    states = sorted({num(r["x_over_x0"]) for r in rows})
    fig, axes = plt.subplots(len(states), 2, figsize=(11, 0.45 * len({r["key"] for r in rows}) * len(states) + 1.5),
                             squeeze=False)
    for i, x in enumerate(states):
        for j, (key, label) in enumerate([("diameter_ratio", "D/D0"), ("volume_ratio", "V/V0")]):
            ax = axes[i][j]
            sel = [r for r in rows if num(r["x_over_x0"]) == x and r["quantity"] == key]
            sel.sort(key=lambda r: abs(num(r["elasticity"])) if math.isfinite(num(r["elasticity"])) else -1)
            e = np.array([num(r["elasticity"]) for r in sel])
            colors = ["#b03a2e" if v < 0 else "#2c6fbb" for v in e]
            ax.barh(range(len(sel)), np.nan_to_num(e), color=colors)
            ax.set_yticks(range(len(sel)))
            ax.set_yticklabels([r["key"] + ("" if r["steady"] == "true" else " (failed)") for r in sel], fontsize=8)
            ax.axvline(0, color="k", lw=0.8)
            ax.set_xlabel(f"elasticity of {label}: (d{label} / {label}) / (dp / p)")
            ax.set_title(f"X/X0 = {x:g}", fontsize=9)
    step = num(rows[0]["value_plus"]) / num(rows[0]["value"]) - 1.0 if rows else math.nan
    fig.suptitle(f"{cell}: sensitivity at the dried states (each key scaled by 1 ± {step:.3g})")
    fig.tight_layout()
    return save(fig, figdir, f"{cell}_tornado", formats)


def plot_calibration(folder, figdir, formats):
    import json
    path = os.path.join(folder, "calibration.csv")
    cell = comment_cell(path, "cell")
    rows = read_csv(path)
    with open(os.path.join(folder, "calibration.json")) as f:
        info = json.load(f)
    curve = read_csv(os.path.join(folder, info["curve_series"], "series.csv")) if info.get("curve_series") else []
    keys = [k for k, _ in QUANTITIES] + ["volume_ratio"]
    used = [k for k in keys if any(r["quantity"] == k for r in rows)]
    labels = dict(QUANTITIES + [("volume_ratio", "V/V0")])
    fig, axes = plt.subplots(1, len(used), figsize=(3.6 * len(used), 3.4), squeeze=False)
    for ax, key in zip(axes[0], used):
        if curve:
            cx = np.array([num(r["x_over_x0"]) for r in curve])
            cy = np.array([num(r[key]) for r in curve])
            ax.plot(cx, cy, "-", color=WALL_GREEN, label="fitted model")
        sel = [r for r in rows if r["quantity"] == key]
        x = np.array([num(r["x_over_x0"]) for r in sel])
        y = np.array([num(r["measured"]) for r in sel])
        sd = np.array([num(r["measured_sd"]) if r["measured_sd"] else 0.0 for r in sel])
        ax.errorbar(x, y, yerr=sd, fmt="o", color="k", ms=4, capsize=3, label="measured")
        ax.set_xlabel("X/X0")
        ax.set_ylabel(labels[key])
        ax.set_xlim(0, 1.05)
        ax.legend(fontsize=7)
    fit = ", ".join(f"{f['key']} = {f['value']:.4g}" + (f" ± {f['sd']:.2g}" if f.get("sd") is not None else "")
                    for f in info["fit"])
    fig.suptitle(f"{cell}: calibration to {os.path.basename(info['data'])}: {fit}", fontsize=9)
    fig.tight_layout()
    return save(fig, figdir, f"{cell}_calibration", formats)


def plot_resolution_all_cells(folders, figdir, formats):
    """D/D0 at each dried state against the wall spacing, one line per cell (a folder of several
    cells' convergence folders, DIR/<cell>/convergence.csv)."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for folder in folders:
        path = os.path.join(folder, "convergence.csv")
        cell = comment_cell(path, os.path.basename(folder))
        rows = read_csv(path)
        for x in sorted({num(r["x_over_x0"]) for r in rows if num(r["x_over_x0"]) < 1}):
            sel = [r for r in rows if num(r["x_over_x0"]) == x]
            h = np.array([num(r["relative_spacing"]) for r in sel])
            for ax, key in zip(axes, ("diameter_ratio", "volume_ratio")):
                y = np.array([num(r[key]) if r["steady"] == "true" else math.nan for r in sel])
                # each cell relative to its own finest level, so that the four fit one scale
                ax.plot(h, y - y[np.argmin(h)], "o-", label=f"{cell}, X/X0 = {x:g}")
    for y in (-0.005, 0.005):  # docs/convergence.md's goal for D/D0, paper's resolution to twice it
        axes[0].axhline(y, color="0.5", lw=0.8, ls="--")
    for ax, label in zip(axes, ("D/D0", "V/V0")):
        ax.axhline(0, color="0.6", lw=0.8)
        ax.axvline(1.0, color="0.7", lw=0.8, ls=":")
        ax.set_xlim(left=0)
        ax.set_xlabel("wall spacing / paper's")
        ax.set_ylabel(f"{label} minus its value at the finest level")
        ax.legend(fontsize=7)
    fig.suptitle("resolution convergence of the dried shape (paper's resolution at 1)")
    fig.tight_layout()
    return save(fig, figdir, "resolution_all_cells", formats)


def plot_study(folder, figdir, formats):
    """The figures of a study folder (convergence, sensitivity, calibrate), or [] if it is none.
    A folder of several cells' study folders gets each one's figures, and for convergence one
    figure of all."""
    if not any(os.path.isfile(os.path.join(folder, f)) for f in ("convergence.csv", "sensitivity.csv", "calibration.csv")):
        subs = [os.path.join(folder, d) for d in sorted(os.listdir(folder)) if os.path.isdir(os.path.join(folder, d))]
        studies = [d for d in subs if any(os.path.isfile(os.path.join(d, f))
                                          for f in ("convergence.csv", "sensitivity.csv", "calibration.csv"))]
        written = []
        for d in studies:
            written += plot_study(d, figdir, formats)
        conv = [d for d in studies if os.path.isfile(os.path.join(d, "convergence.csv"))]
        if len(conv) > 1:
            written += plot_resolution_all_cells(conv, figdir, formats)
        return written
    written = []
    if os.path.isfile(os.path.join(folder, "convergence.csv")):
        written += plot_resolution(folder, figdir, formats)
    if os.path.isfile(os.path.join(folder, "sensitivity.csv")):
        written += plot_tornado(folder, figdir, formats)
    if os.path.isfile(os.path.join(folder, "calibration.csv")):
        written += plot_calibration(folder, figdir, formats)
    return written


def plot_tissue(folder, figdir, formats):
    """The figures of a `celldry tissue` folder: volumes and porosity against X/X0, the spread of
    the cells' D/D0, sections like a light micrograph and 3-D views coloured by cell."""
    path = os.path.join(folder, "tissue.csv")
    rows = read_csv(path)
    cell = comment_cell(path, "tissue")
    x = np.array([num(r["x_over_x0"]) for r in rows])
    paths = []
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6))
    a.plot(x, [num(r["cells_volume_ratio"]) for r in rows], "o-", label="cells V/V0")
    a.plot(x, [num(r["envelope_volume_ratio"]) for r in rows], "s--", label="envelope V/V0")
    a.set_xlabel("X/X0"); a.set_ylabel("volume ratio"); a.legend(); a.invert_xaxis()
    b.plot(x, [num(r["porosity"]) for r in rows], "o-", color="k")
    b.set_xlabel("X/X0"); b.set_ylabel("porosity"); b.invert_xaxis()
    fig.suptitle(f"{cell} tissue: volumes and porosity")
    paths += save(fig, figdir, f"{cell}_tissue_volumes", formats)
    cells_csv = os.path.join(folder, "cells.csv")
    if os.path.isfile(cells_csv):
        crows = read_csv(cells_csv)
        xs = sorted({num(r["x_over_x0"]) for r in crows}, reverse=True)
        data = [[num(r["diameter_ratio"]) for r in crows if num(r["x_over_x0"]) == xv] for xv in xs]
        fig, ax = plt.subplots(figsize=(5.5, 3.6))
        for k, (xv, d) in enumerate(zip(xs, data)):
            ax.scatter(np.full(len(d), k) + np.linspace(-0.15, 0.15, len(d)), d, s=12, color=WALL_GREEN)
        ax.set_xticks(range(len(xs)), [f"{xv:g}" for xv in xs])
        ax.set_xlabel("X/X0"); ax.set_ylabel("cell D/D0")
        ax.set_title(f"{cell} tissue: every cell's D/D0")
        paths += save(fig, figdir, f"{cell}_tissue_cell_diameters", formats)
    states = [(xv, d) for xv, d in state_folders(folder) if os.path.isfile(os.path.join(d, "final.xyz"))]
    if not states:
        return paths
    frames = [(xv, read_xyz_cells(os.path.join(d, "final.xyz"))) for xv, d in states]
    colours = plt.get_cmap("tab10")
    # sections through the block's middle (z), the wall within a thin slab: the cell outlines
    fig, axes = plt.subplots(1, len(frames), figsize=(2.8 * len(frames), 3.0), squeeze=False)
    fresh_wall = frames[0][1]["wall"][0]
    pad = 0.05 * np.ptp(fresh_wall[:, :2], axis=0)
    xlim = (fresh_wall[:, 0].min() - pad[0], fresh_wall[:, 0].max() + pad[0])  # the same frame for every state
    ylim = (fresh_wall[:, 1].min() - pad[1], fresh_wall[:, 1].max() + pad[1])
    section_cell = None
    for ax, (xv, f) in zip(axes[0], frames):
        wall, ids = f["wall"]
        # the plane through the centre of the cell nearest the block's middle in the fresh state
        # (the lower of two equally near, whatever the rounding), through that cell in every state:
        # the same layer even where the cells' centres are not level (Voronoi cells)
        cell_ids = np.unique(ids)
        centres = np.array([wall[ids == c].mean(axis=0) for c in cell_ids])
        radius = np.median([np.abs(wall[ids == c] - wall[ids == c].mean(axis=0)).max() for c in cell_ids])
        if section_cell is None:
            middle = 0.5 * (wall[:, 2].min() + wall[:, 2].max())
            key = [(round(abs(z - middle) / (0.05 * radius)), z) for z in centres[:, 2]]
            section_cell = cell_ids[min(range(len(key)), key=lambda k: key[k])]
        zc = centres[list(cell_ids).index(section_cell), 2]
        slab = 0.08 * radius
        inside = np.abs(wall[:, 2] - zc) < slab
        if "fluid" in f:
            fl, fid = f["fluid"]
            near = np.abs(fl[:, 2] - zc) < slab
            ax.scatter(fl[near, 0], fl[near, 1], s=2, color=FLUID_BLUE, alpha=0.4, linewidths=0)
        ax.scatter(wall[inside, 0], wall[inside, 1], s=3, c=[colours(c % 10) for c in ids[inside]], linewidths=0)
        ax.set_xlim(*xlim); ax.set_ylim(*ylim)
        ax.set_aspect("equal")
        ax.set_title(f"X/X0 = {xv:g}", fontsize=9)
        ax.set_xlabel("x [um]")
    axes[0][0].set_ylabel("y [um]")
    fig.suptitle(f"{cell} tissue: section through a layer of cells (walls by cell, fluid blue)")
    paths += save(fig, figdir, f"{cell}_tissue_sections", formats)
    # 3-D views of the walls, coloured by cell: the fresh and the driest state
    shown = [frames[0]] + ([frames[-1]] if len(frames) > 1 else [])
    fig = plt.figure(figsize=(4.2 * len(shown), 4.2))
    for k, (xv, f) in enumerate(shown):
        ax = fig.add_subplot(1, len(shown), k + 1, projection="3d")
        wall, ids = f["wall"]
        ax.scatter(wall[:, 0], wall[:, 1], wall[:, 2], s=1, c=[colours(c % 10) for c in ids], alpha=0.7)
        ax.set_box_aspect(tuple(np.ptp(wall, axis=0) + 1e-9))
        ax.set_title(f"X/X0 = {xv:g}", fontsize=9)
        ax.set_axis_off()
    fig.suptitle(f"{cell} tissue: the walls, coloured by cell")
    paths += save(fig, figdir, f"{cell}_tissue_3d", formats)
    return paths


def compression_folders(root):
    """[folder] of the compression tests under root (root itself, or its sub-folders, sorted)."""
    if os.path.isfile(os.path.join(root, "compression.csv")):
        return [root]
    return [os.path.join(root, e) for e in sorted(os.listdir(root))
            if os.path.isfile(os.path.join(root, e, "compression.csv"))]


def read_compression(folder):
    """(folder, rows of compression.csv, compression.json) of one `celldry compress` folder."""
    rows = read_csv(os.path.join(folder, "compression.csv"))
    with open(os.path.join(folder, "compression.json")) as f:
        info = json.load(f)
    return folder, rows, info


def plot_compression(tests, figdir, formats, name=None):
    """The figures of `celldry compress` tests (read_compression of one folder, or of several side
    by side, e.g. one per dryness state): the force-strain curves on one plot, pressure and contact
    area against strain, and sections of the first test's cell between its plates at every step.
    The figures' names start with `name` (default: the first test's cell)."""
    cell = name or tests[0][2].get("cell", "cell")
    def label(info):
        text = f"X/X0 = {info['x_over_x0']:g}, {info['drainage']}"
        if info["drainage"] == "timed":
            speed = info.get("speed_m_per_s", 0.0)
            text += f" {speed * 1e6:g} um/s" if speed > 0 else ", instant steps"
            if info.get("hold_s", 0.0) > 0:
                text += f", hold {info['hold_s']:g} s"
        return text
    paths = []
    fig, ax = plt.subplots(figsize=(5.5, 4))
    # curves an order of magnitude apart (a dried cell's and a fresh one's) share a log axis, from
    # the first loaded step
    loaded = [num(r["force_n"]) for _, rows, _ in tests for r in rows if r["phase"] == "load" and num(r["force_n"]) > 0]
    log = bool(loaded) and max(loaded) > 20 * min(loaded)
    for k, (_, rows, info) in enumerate(tests):
        colour = plt.get_cmap("tab10")(k % 10)
        for phase, style in (("load", "o-"), ("unload", "s--")):
            first = () if log else ("start",)
            pick = [r for r in rows if r["phase"] in (phase,) + first] if phase == "load" else \
                   [r for r in rows if r["phase"] == "unload" and (not log or num(r["strain"]) > 0)]
            if pick:
                ax.plot([num(r["strain"]) for r in pick], [num(r["force_n"]) * 1e3 for r in pick], style, color=colour,
                        label=label(info) + ("" if phase == "load" else ", unloading"))
    if log:
        ax.set_yscale("log")
    ax.set_xlabel("nominal strain (plate displacement / height)"); ax.set_ylabel("force on a plate [mN]")
    ax.legend(fontsize=8)
    ax.set_title(f"{cell}: compression between frictionless plates")
    paths += save(fig, figdir, f"{cell}_compression_force", formats)
    fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6))
    for k, (_, rows, info) in enumerate(tests):
        colour = plt.get_cmap("tab10")(k % 10)
        load = [r for r in rows if r["phase"] in ("start", "load")]
        e = [num(r["strain"]) for r in load]
        a.plot(e, [num(r["pressure_kpa"]) for r in load], "o-", color=colour, label=label(info))
        b.plot(e, [0.5 * (num(r["area_lower_um2"]) + num(r["area_upper_um2"])) for r in load], "o-", color=colour)
        b.plot(e, [num(r["force_n"]) / (num(r["pressure_kpa"]) * 1e3) * 1e12 for r in load], ":", color=colour)
    a.set_xlabel("nominal strain"); a.set_ylabel("pressure on the wall [kPa]"); a.legend(fontsize=8)
    b.set_xlabel("nominal strain"); b.set_ylabel("contact area [um^2]")
    b.set_title("nodal area (solid), F / P (dotted)", fontsize=9)
    fig.tight_layout()
    paths += save(fig, figdir, f"{cell}_compression_pressure_area", formats)
    # timed tests: the force and the pressure against the test's time (the loading at a speed, and
    # the hold's relaxation as water leaves)
    timed = [(folder, rows, info) for folder, rows, info in tests if info["drainage"] == "timed"]
    if timed:
        fig, (a, b) = plt.subplots(1, 2, figsize=(9, 3.6))
        for k, (_, rows, info) in enumerate(tests):
            if info["drainage"] != "timed":
                continue
            colour = plt.get_cmap("tab10")(k % 10)
            pick = [r for r in rows if r["phase"] in ("start", "load", "hold") and r["steady"] == "true"]
            t = [num(r["time_s"]) for r in pick]
            a.plot(t, [num(r["force_n"]) * 1e3 for r in pick], "o-", color=colour, label=label(info))
            b.plot(t, [num(r["pressure_kpa"]) for r in pick], "o-", color=colour)
        a.set_xlabel("time [s]"); a.set_ylabel("force on a plate [mN]"); a.legend(fontsize=8)
        b.set_xlabel("time [s]"); b.set_ylabel("pressure on the wall [kPa]")
        b.set_title("water leaves through the wall", fontsize=9)
        fig.tight_layout()
        paths += save(fig, figdir, f"{cell}_compression_time", formats)
    # sections of the first test: the wall (and fluid) within a thin slab about y = the centre
    folder, rows, info = tests[0]
    steps = [(k, os.path.join(folder, f"step_{k:03d}", "final.xyz")) for k in range(len(rows))]
    steps = [(k, p) for k, p in steps if os.path.isfile(p) and rows[k]["phase"] in ("start", "load")]
    if steps:
        first, first_ids = read_xyz_cells(steps[0][1])["wall"]
        cell_ids = list(np.unique(first_ids))
        centres = np.array([first[first_ids == c].mean(axis=0) for c in cell_ids])
        radius = np.median([np.abs(first[first_ids == c] - centres[i]).max() for i, c in enumerate(cell_ids)])
        # the plane y = the centre of the cell nearest the wall's middle in y (one cell: its centre;
        # a tissue block: through a layer of cells, not along the walls between them), followed
        # through every step; the lower of two equally near, whatever the rounding
        middle = 0.5 * (first[:, 1].min() + first[:, 1].max())
        key = [(round(abs(y - middle) / (0.05 * radius)), y) for y in centres[:, 1]]
        section_cell = cell_ids[min(range(len(key)), key=lambda k: key[k])]
        lo, hi = first.min(axis=0), first.max(axis=0)
        width = (hi[0] - lo[0]) + 0.8 * radius
        fig, axes = plt.subplots(1, len(steps), figsize=(2.4 * len(steps) * max(1.0, width / (2.8 * radius)), 2.9),
                                 squeeze=False)
        colours = plt.get_cmap("tab10")
        for ax, (k, p) in zip(axes[0], steps):
            f = read_xyz_cells(p)
            wall, ids = f["wall"]
            yc = wall[ids == section_cell, 1].mean()
            slab = 0.08 * radius
            near = np.abs(wall[:, 1] - yc) < slab
            if "fluid" in f:
                fl = f["fluid"][0]
                nf = np.abs(fl[:, 1] - yc) < slab
                ax.scatter(fl[nf, 0], fl[nf, 2], s=2, color=FLUID_BLUE, alpha=0.4, linewidths=0)
            ax.scatter(wall[near, 0], wall[near, 2], s=3, linewidths=0,
                       c=[colours(c % 10) for c in ids[near]] if len(cell_ids) > 1 else WALL_GREEN)
            m = info["steps"][k]["measured"]
            reach = info.get("plate_range_m", 0.0)  # where the plate's push begins: the surface the wall meets
            for z in (m["lower_plate_m"] + reach, m["upper_plate_m"] - reach):
                ax.axhline(z * 1e6, color="k", lw=1.5)
            ax.set_xlim(lo[0] - 0.4 * radius, hi[0] + 0.4 * radius)
            ax.set_ylim(lo[2] - 0.15 * radius, hi[2] + 0.15 * radius)
            ax.set_aspect("equal")
            ax.set_title(f"strain {num(rows[k]['strain']):.2f}", fontsize=9)
            ax.set_xlabel("x [um]")
        axes[0][0].set_ylabel("z [um]")
        walls = "walls by cell" if len(cell_ids) > 1 else "wall green"
        fig.suptitle(f"{cell}, {label(info)}: section between the plates ({walls}, fluid blue)")
        paths += save(fig, figdir, f"{cell}_compression_sections", formats)
    return paths


def plot_paper_compression(root, figdir, formats):
    """The compression tests of a `celldry paper --compress` folder (root/compression/<test>): the
    single cell's tests on one set of figures, fresh first, and the tissue block's on its own."""
    folder = os.path.join(root, "compression")
    if not os.path.isdir(folder):
        return []
    tests = [read_compression(f) for f in compression_folders(folder)]
    paths = []
    for tissue in (False, True):
        pick = sorted([t for t in tests if (t[2].get("cells", 1) > 1) == tissue], key=lambda t: -t[2]["x_over_x0"])
        if pick:
            cell = pick[0][2].get("cell", "cell")
            paths += plot_compression(pick, figdir, formats, f"{cell}_tissue" if tissue else cell)
    return paths


def plot_cell(task):
    """Every figure of one series (run in a worker process); returns its rows and the files written."""
    cell, folder, figdir, formats = task
    rows = read_csv(os.path.join(folder, "series.csv"))
    written = plot_ratios(cell, rows, figdir, formats)
    written += plot_states(cell, folder, figdir, formats)
    written += plot_convergence(cell, folder, figdir, formats)
    return rows, written


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("dir", help="celldry output folder (paper, series, tissue, compress or a folder of compress "
                                "folders, run or a study)")
    ap.add_argument("--out", help="figure folder (default DIR/figures)")
    ap.add_argument("--formats", default="png,svg", help="comma-separated formats (default png,svg)")
    ap.add_argument("--jobs", type=int, default=0,
                    help="worker processes, one series each (default: the CPUs this process may use, at most one per series)")
    a = ap.parse_args(argv)
    if not os.path.isdir(a.dir):
        print(f"celldry plot: '{a.dir}' is not a folder", file=sys.stderr)
        return 2
    formats = [f for f in a.formats.split(",") if f]
    bad = [f for f in formats if f not in ("png", "svg", "pdf")]
    if bad:
        print(f"celldry plot: --formats: '{bad[0]}' is not allowed; allowed: png, svg, pdf", file=sys.stderr)
        return 2
    if a.jobs < 0:
        print(f"celldry plot: --jobs = {a.jobs} is not allowed; allowed: 0 (the CPUs this process may use) or more", file=sys.stderr)
        return 2
    figdir = a.out or os.path.join(a.dir, "figures")
    os.makedirs(figdir, exist_ok=True)
    if os.path.isfile(os.path.join(a.dir, "tissue.csv")):  # a tissue folder
        for p in plot_tissue(a.dir, figdir, formats):
            print(p)
        return 0
    folders = compression_folders(a.dir)
    if folders:  # one compression test, or a folder of them: their curves on one plot
        for p in plot_compression([read_compression(f) for f in folders], figdir, formats):
            print(p)
        return 0
    written = plot_study(a.dir, figdir, formats)
    if written:  # a study folder: its level or evaluation series are not figures of their own
        for p in written:
            print(p)
        return 0
    series = find_series(a.dir)
    loaded = []
    tasks = [(cell, folder, figdir, formats) for cell, folder in series]
    jobs = min(len(tasks), a.jobs or len(os.sched_getaffinity(0)))
    if jobs > 1:  # the series' figures are independent: one worker process each (fork: no re-import)
        with multiprocessing.get_context("fork").Pool(jobs) as pool:
            results = pool.map(plot_cell, tasks, chunksize=1)
    else:
        results = [plot_cell(t) for t in tasks]
    for (cell, _, _, _), (rows, files) in zip(tasks, results):  # in the series' order, whatever the jobs
        loaded.append((cell, rows))
        written += files
    if loaded:
        written += plot_all_diameters(loaded, figdir, formats)
    written += plot_paper_compression(a.dir, figdir, formats)
    if not series:  # a single `celldry run` folder
        written += plot_convergence(os.path.basename(os.path.abspath(a.dir)), a.dir, figdir, formats)
    if not written:
        print(f"celldry plot: nothing to plot in '{a.dir}' (no series.csv or history.csv)", file=sys.stderr)
        return 2
    for p in written:
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
