"""Sweeps the fresh apple cell's turgor pressure and prints (and plots) how its steady size and
its dried shrinkage follow. Each turgor is a celldry series (fresh, then X/X0 = 0.5), its
osmotic potential set to -turgor (the model's steady state needs P + Pi = 0).

    python3 examples/turgor_sweep.py                  # coarse cells, about half a minute
    python3 examples/turgor_sweep.py --resolution paper --out sweep

Writes one folder per turgor under --out (default: a temporary folder) and turgor_sweep.png."""
import argparse
import os
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import celldry  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cell", default="apple")
    ap.add_argument("--turgor-kpa", default="50,100,150,200,250", help="comma-separated turgor values [kPa]")
    ap.add_argument("--resolution", default="coarse", choices=["coarse", "paper"])
    ap.add_argument("--out", default=None, help="folder for the runs (default: a new temporary folder)")
    args = ap.parse_args()
    out = args.out or tempfile.mkdtemp(prefix="turgor-sweep-")

    rows = []
    for p in [float(v) for v in args.turgor_kpa.split(",")]:
        s = celldry.series(args.cell, states=[1, 0.5], resolution=args.resolution,
                           set={"cell.turgor_kpa": p, "cell.osmotic_potential_kpa": -p},
                           out=os.path.join(out, f"turgor_{p:g}kPa"))
        fresh, dried = s.states[1.0], s.states[0.5]
        rows.append((p, fresh["radius_m"] * 1e6, s.tables["series"]["diameter_ratio"][1], fresh["mce"],
                     bool(s["all_steady"])))
        print(f"turgor {p:6.1f} kPa: fresh radius {rows[-1][1]:7.3f} um, D/D0 at X/X0 = 0.5 {rows[-1][2]:.4f}, "
              f"fresh MCE {100 * fresh['mce']:+.3f} %, steady {rows[-1][4]}, {dried['steps']} steps")

    fig, (a, b) = plt.subplots(1, 2, figsize=(8, 3.2), constrained_layout=True)
    p = [r[0] for r in rows]
    a.plot(p, [r[1] for r in rows], "o-")
    a.set_xlabel("turgor pressure [kPa]")
    a.set_ylabel("fresh cell radius [µm]")
    b.plot(p, [r[2] for r in rows], "o-")
    b.set_xlabel("turgor pressure [kPa]")
    b.set_ylabel("D/D0 at X/X0 = 0.5")
    fig.suptitle(f"{args.cell}, {args.resolution} resolution (celldry {celldry.__version__})")
    png = os.path.join(out, "turgor_sweep.png")
    fig.savefig(png, dpi=150)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
