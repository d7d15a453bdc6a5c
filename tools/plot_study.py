#!/usr/bin/env python3
"""Draw the oil-study plots from the files `dexmon study` writes into DIR.

Usage: plot_study.py DIR
Reads DIR/study.csv, DIR/viscosity_sweep.csv, DIR/ellipsoids.json, DIR/table2.csv and
writes DIR/fig8_imean_vs_pressure.png, DIR/fig8_imean_vs_depth.png,
DIR/fig6_imean_vs_viscosity.png, DIR/fig5_ellipsoids.png (paper Figures 8, 6, 5).
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

OIL_LABEL = {
    "hydraulic_22": "22# hydraulic oil",
    "hydraulic_10": "10# hydraulic oil",
    "synthetic": "synthetic oil (kerosene + transformer oil)",
    "none": "no oil (dry)",
}


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def series(rows, key_x):
    """{(oil, posture): (x[], i_mean[])} in file order."""
    out = {}
    for r in rows:
        k = (r["oil"], r["posture"])
        xs, ys = out.setdefault(k, ([], []))
        xs.append(float(r[key_x]))
        ys.append(float(r["i_mean_m"]))
    return out


def label(oil, posture, postures):
    name = OIL_LABEL.get(oil, oil)
    return name if len(postures) == 1 else f"{name}, {posture}"


def paper_points(table2):
    """Paper Table 2 rows that use the default oil: (depth_m, pressure_mpa, I_mean)."""
    return [(float(r["depth_m"]), float(r["pressure_mpa"]), float(r["paper_m"]), r["oil"])
            for r in table2]


def plot_fig8(rows, table2, outdir, postures, key, xlabel, fname, depth_per_mpa, dry_m):
    fig, ax = plt.subplots(figsize=(7.5, 4.8), dpi=120)
    for (oil, posture), (xs, ys) in series(rows, key).items():
        ax.plot(xs, ys, "-", lw=1.8, label=label(oil, posture, postures))
    if dry_m is not None:
        ax.axhline(dry_m, color="0.5", ls="--", lw=1, label=f"no oil (dry joint): {dry_m:.3f} m")
    xi = 0 if key == "depth_m" else 1
    for dry, style in ((False, "ks"), (True, "ko")):
        pts = [p for p in paper_points(table2) if (p[3] == "none") == dry]
        if pts:
            ax.plot([p[xi] for p in pts], [p[2] for p in pts], style, ms=5, mfc="none" if dry else "k",
                    label="paper Table 2, " + ("no oil" if dry else OIL_LABEL.get(pts[0][3], pts[0][3])))
    ax.set_xlabel(xlabel)
    ax.set_ylabel("dynamic dexterity $I_{mean}$ (m)")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.set_title("Dynamic dexterity against " + ("depth" if key == "depth_m" else "pressure")
                 + " per compensating oil (cf. paper Fig. 8)")
    if key == "pressure_mpa" and depth_per_mpa:
        sec = ax.secondary_xaxis("top", functions=(lambda p: p * depth_per_mpa,
                                                   lambda d: d / depth_per_mpa))
        sec.set_xlabel("equivalent depth (m)")
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, fname))
    plt.close(fig)


def plot_fig6(rows, sweep, outdir, postures):
    fig, ax = plt.subplots(figsize=(7.5, 4.8), dpi=120)
    if sweep:
        by_post = {}
        for r in sweep:
            xs, ys = by_post.setdefault(r["posture"], ([], []))
            xs.append(float(r["nu_cst"]))
            ys.append(float(r["i_mean_m"]))
        for posture, (xs, ys) in by_post.items():
            ax.plot(xs, ys, "-", color="0.3", lw=1.5,
                    label=f"viscosity sweep ({sweep[0]['oil']} density)"
                    + ("" if len(postures) == 1 else f", {posture}"))
    for (oil, posture), (xs, ys) in series(rows, "nu_cst").items():
        ax.plot(xs, ys, "o", ms=3.5, label=label(oil, posture, postures) + " over the pressure range")
    ax.set_xscale("log")
    ax.set_xlabel("kinematic viscosity of the compensating oil $\\nu$ (cSt)")
    ax.set_ylabel("dynamic dexterity $I_{mean}$ (m)")
    ax.set_ylim(bottom=0)
    ax.grid(True, which="both", alpha=0.3)
    ax.set_title("Dynamic dexterity against oil viscosity (cf. paper Fig. 6)")
    ax.legend(fontsize=8, loc="lower left")
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "fig6_imean_vs_viscosity.png"))
    plt.close(fig)


def ellipsoid_mesh(radii, dirs, n=28):
    """Surface points of the ellipsoid with semi-axes radii[i] along the row dirs[i]."""
    u = np.linspace(0.0, 2.0 * np.pi, n)
    v = np.linspace(0.0, np.pi, n // 2)
    unit = np.stack([np.outer(np.cos(u), np.sin(v)), np.outer(np.sin(u), np.sin(v)),
                     np.outer(np.ones_like(u), np.cos(v))])
    e = np.asarray(dirs, float)            # rows e_i
    pts = np.einsum("i,ij,iab->jab", np.asarray(radii, float), e, unit)
    return pts[0], pts[1], pts[2]


def plot_fig5(ells, outdir):
    n = len(ells)
    if n == 0:
        return
    cols = 3
    rows = (n + 1 + cols - 1) // cols      # one panel extra for the projection overlay
    fig = plt.figure(figsize=(4.2 * cols, 4.0 * rows), dpi=110)
    lim = np.ceil(max(max(e["dis_m"]) for e in ells) * 1.05 / 0.2) * 0.2   # round ticks
    for k, e in enumerate(ells):
        ax = fig.add_subplot(rows, cols, k + 1, projection="3d")
        x, y, z = ellipsoid_mesh(e["dis_m"], e["axis_dirs"])
        ax.plot_surface(x, y, z, color="tab:blue", alpha=0.25, linewidth=0)
        ax.plot_wireframe(x, y, z, color="tab:blue", linewidth=0.3, rstride=2, cstride=2)
        for i in range(3):
            d = np.asarray(e["axis_dirs"][i]) * e["dis_m"][i]
            ax.plot([-d[0], d[0]], [-d[1], d[1]], [-d[2], d[2]], color="C%d" % (i + 1), lw=2)
        ticks = [-0.5 * lim, 0, 0.5 * lim]
        for setlim, setticks in ((ax.set_xlim, ax.set_xticks), (ax.set_ylim, ax.set_yticks),
                                 (ax.set_zlim, ax.set_zticks)):
            setlim(-lim, lim)
            setticks(ticks)
        ax.tick_params(labelsize=7)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_zlabel("z (m)")
        dis = ", ".join(f"{d:.3f}" for d in e["dis_m"])
        acc = ", ".join(f"{a:.2f}" for a in e["axes_m_s2"])
        ax.set_title(f"({chr(97 + k)}) {e['label']}\nDis = {dis} m, I_mean = {e['i_mean_m']:.3f} m"
                     f"\na_max = {acc} m/s²", fontsize=8)
    ax = fig.add_subplot(rows, cols, n + 1)
    t = np.linspace(0, 2 * np.pi, 200)
    for k, e in enumerate(ells):
        # Projection of the ellipsoid onto the base x-z plane: the 2x2 shape matrix of
        # P·E·diag(Dis²)·Eᵀ·Pᵀ gives its outline exactly.
        E = np.asarray(e["axis_dirs"], float).T
        S = E @ np.diag(np.square(e["dis_m"])) @ E.T
        P = S[np.ix_([0, 2], [0, 2])]
        w, V = np.linalg.eigh(P)
        pts = V @ np.diag(np.sqrt(np.maximum(w, 0))) @ np.vstack([np.cos(t), np.sin(t)])
        ax.plot(pts[0], pts[1], lw=1.6, label=f"({chr(97 + k)}) {e['label']}")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlim(-lim, 2.8 * lim)   # room on the right for the legend
    ax.set_xlabel("x (m)")
    ax.set_ylabel("z (m)")
    ax.grid(True, alpha=0.3)
    ax.set_title("projections onto the base x–z plane", fontsize=9)
    ax.legend(fontsize=7, loc="center right")
    fig.suptitle("Dynamic dexterity ellipsoid (reach in 1 s along the acceleration-ellipsoid axes) "
                 "against depth (cf. paper Fig. 5)", fontsize=11)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, "fig5_ellipsoids.png"))
    plt.close(fig)


def main(argv):
    if len(argv) != 2:
        sys.stderr.write(__doc__)
        return 2
    outdir = argv[1]
    rows = read_csv(os.path.join(outdir, "study.csv"))
    sweep_path = os.path.join(outdir, "viscosity_sweep.csv")
    sweep = read_csv(sweep_path) if os.path.exists(sweep_path) else []
    t2_path = os.path.join(outdir, "table2.csv")
    table2 = read_csv(t2_path) if os.path.exists(t2_path) else []
    with open(os.path.join(outdir, "ellipsoids.json")) as f:
        ells = json.load(f)
    postures = sorted({r["posture"] for r in rows})
    rank_path = os.path.join(outdir, "ranking.csv")
    dry_m = float(read_csv(rank_path)[0]["dry_i_m"]) if os.path.exists(rank_path) else None
    depth_per_mpa = 0.0
    for r in rows:
        if float(r["pressure_mpa"]) > 0:
            depth_per_mpa = float(r["depth_m"]) / float(r["pressure_mpa"])
            break
    plot_fig8(rows, table2, outdir, postures, "pressure_mpa", "pressure (MPa)",
              "fig8_imean_vs_pressure.png", depth_per_mpa, dry_m)
    plot_fig8(rows, table2, outdir, postures, "depth_m", "equivalent depth (m)",
              "fig8_imean_vs_depth.png", depth_per_mpa, dry_m)
    plot_fig6(rows, sweep, outdir, postures)
    plot_fig5(ells, outdir)
    for f in ("fig8_imean_vs_pressure.png", "fig8_imean_vs_depth.png",
              "fig6_imean_vs_viscosity.png", "fig5_ellipsoids.png"):
        print(os.path.join(outdir, f))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
