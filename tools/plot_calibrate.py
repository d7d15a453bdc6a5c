#!/usr/bin/env python3
"""dexmon calibrate's figure: per joint, the measured motor-shaft torque K_t i against the fit
of doc/MODEL.md §9's balance (DIR/calibration.csv), one panel a joint, coloured by pressure.
usage: plot_calibrate.py DIR   (writes DIR/calibration.png)"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    out = sys.argv[1]
    rows = {}
    with open(os.path.join(out, "calibration.csv")) as f:
        for r in csv.DictReader(f):
            rows.setdefault(int(r["joint"]), []).append(
                (float(r["fitted_nm"]), float(r["measured_nm"]), float(r["pressure_mpa"])))
    fig, axes = plt.subplots(2, 3, figsize=(12, 7.5))
    for j, ax in zip(range(1, 7), axes.flat):
        pts = rows.get(j, [])
        if pts:
            fit, meas, p = zip(*pts)
            sc = ax.scatter(fit, meas, c=p, s=4, cmap="viridis", vmin=0, vmax=115)
            lo, hi = min(fit + meas), max(fit + meas)
            ax.plot([lo, hi], [lo, hi], "k-", lw=0.8)
        ax.set_title(f"joint {j} ({len(pts)} samples)")
        ax.set_xlabel("fitted K_t i (N m, motor)")
        ax.set_ylabel("measured K_t i (N m, motor)")
    if rows:
        fig.colorbar(sc, ax=axes, label="pressure (MPa)", shrink=0.8)
    fig.suptitle("dexmon calibrate: measured against fitted motor torque")
    fig.savefig(os.path.join(out, "calibration.png"), dpi=110)


if __name__ == "__main__":
    main()
