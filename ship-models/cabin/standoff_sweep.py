#!/usr/bin/env python3
"""Stand-off sweep of the side-protection cabin (Peng et al. 2019, Section 4.5).

Moves the cabin_blast charge of cabin.yaml away from the broadside shell (the plane y = 0, the
charge outboard at y = R), runs each case, and plots the peak deflection of the shell and the
torn area against the shock factor sqrt(W)/R [kg^0.5/m]. Writes OUT/standoff_sweep.csv and
OUT/standoff_sweep.png (docs/python.md).

    ship-models/cabin/standoff_sweep.py                         # 0.15 ... 0.5 m, the 20 mm cabin
    ship-models/cabin/standoff_sweep.py --spacing 0.04 --end-time 2e-5 --standoffs 0.2 0.4
"""
import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only, no display needed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import yaml  # noqa: E402

import shiprk  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
COLUMNS = ["standoff_m", "charge_mass_kg", "shock_factor", "peak_deflection_m",
           "peak_plastic_strain", "torn_area_m2", "holes"]


def scene_at(base, standoff, spacing, end_time):
    """The scene text of `base` (a dict) with the charge `standoff` m off the shell."""
    data = yaml.safe_load(yaml.safe_dump(base))  # a deep copy
    blasts = [ld for ld in data.get("loads", []) if ld.get("type") == "cabin_blast"]
    if not blasts:
        raise SystemExit("standoff_sweep: the scene has no cabin_blast load to move")
    for ld in blasts:
        x, _, z = ld.get("charge_position", [0.7, 0.25, 0.75])
        ld["charge_position"] = [x, float(standoff), z]
    if spacing:
        data.setdefault("resolution", {})["spacing"] = float(spacing)
    if end_time:
        solver = data.setdefault("solver", {})
        solver["end_time"] = float(end_time)
        output = data.setdefault("output", {})
        # at least five frames and fifty history samples over a shortened run
        output["interval"] = min(float(output.get("interval", end_time)), end_time / 5)
        output["history_interval"] = min(float(output.get("history_interval", end_time)),
                                         end_time / 50)
    return yaml.safe_dump(data, sort_keys=False), float(blasts[0].get("charge_mass", 0.02))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scene", default=os.path.join(HERE, "cabin.yaml"), help="the cabin scene")
    ap.add_argument("--standoffs", type=float, nargs="+", default=[0.15, 0.2, 0.25, 0.35, 0.5],
                    help="charge distances to the broadside shell [m]")
    ap.add_argument("--spacing", type=float, help="particle spacing [m] (default: the scene's)")
    ap.add_argument("--end-time", type=float, help="end time [s] (default: the scene's)")
    ap.add_argument("--shell", default="cabin.shell", help="component whose deflection is plotted")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("-o", "--out", default="standoff-sweep", help="output folder")
    ap.add_argument("-q", "--quiet", action="store_true", help="no progress lines")
    args = ap.parse_args(argv)
    if any(r <= 0 for r in args.standoffs):
        ap.error("--standoffs: every stand-off must be positive [m]")

    with open(args.scene) as f:
        base = yaml.safe_load(f)
    os.makedirs(args.out, exist_ok=True)
    say = (lambda *a: None) if args.quiet else (lambda *a: print(*a, flush=True))
    model, rows = None, []
    for standoff in sorted(args.standoffs, reverse=True):
        text, mass = scene_at(base, standoff, args.spacing, args.end_time)
        scene = shiprk.Scene.from_text(text, args.scene)
        if model is None:  # only the load moves: one model serves every case
            model = shiprk.mesh(scene)
            say(f"sweep: {model}")
            shell = model.component_particles(args.shell)
        case = os.path.join(args.out, f"R{standoff:.3f}")
        run = shiprk.run(scene, model, case, threads=args.threads,
                         progress=None if args.quiet else (lambda line: print("  " + line)))
        res = shiprk.read_results(run["results"])
        u = np.linalg.norm(res.displacement[:, shell, :], axis=2)
        post = shiprk.post(run["results"], os.path.join(case, "post"), vtk=False, pictures=False)
        row = {
            "standoff_m": standoff,
            "charge_mass_kg": mass,
            "shock_factor": math.sqrt(mass) / standoff,
            "peak_deflection_m": float(u.max()),
            "peak_plastic_strain": float(np.nanmax(res.plastic_strain)),
            "torn_area_m2": sum(h["area"] for h in post["holes"]),
            "holes": len(post["holes"]),
        }
        rows.append(row)
        say(f"sweep: R = {standoff} m, shock factor {row['shock_factor']:.3g}: peak deflection "
            f"{row['peak_deflection_m']:.4g} m, torn area {row['torn_area_m2']:.4g} m²")

    rows.sort(key=lambda r: r["shock_factor"])
    csv_path = os.path.join(args.out, "standoff_sweep.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS)
        w.writeheader()
        w.writerows(rows)

    sf = [r["shock_factor"] for r in rows]
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(6, 6))
    top.plot(sf, [r["peak_deflection_m"] for r in rows], "o-")
    top.set_ylabel("peak deflection of the shell [m]")
    bottom.plot(sf, [r["torn_area_m2"] for r in rows], "s-", color="tab:red")
    bottom.set_ylabel("torn area [m²]")
    bottom.set_xlabel("shock factor √W / R [kg^½ / m]")
    top.set_title(f"cabin, W = {rows[0]['charge_mass_kg'] * 1e3:g} g TNT", fontsize=10)
    for ax in (top, bottom):
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    png_path = os.path.join(args.out, "standoff_sweep.png")
    fig.savefig(png_path, dpi=120)
    say(f"sweep: {csv_path}, {png_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
