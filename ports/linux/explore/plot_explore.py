#!/usr/bin/python3
"""Draws DIR/visitation.png, DIR/p_fo.png, DIR/p_of.png from DIR/slice.json (revisit explore)."""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import BoundaryNorm, ListedColormap  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

BIN_EDGES = [0, 5, 15, 25, 35, 45, 55, 65, 75, 85, 95, 100.0001]
BIN_LABELS = ["0–5%", "5–15%", "15–25%", "25–35%", "35–45%", "45–55%",
              "55–65%", "65–75%", "75–85%", "85–95%", "95–100%"]


def load(d):
    with open(d + "/slice.json") as f:
        s = json.load(f)
    shape = (s["ny"], s["nx"])
    arr = lambda k: np.array([np.nan if v is None else v for v in s[k]], float).reshape(shape)
    return s, arr("visitation"), arr("solid"), arr("p_fo"), arr("p_of")


def extent(s):
    return [s["x0"], s["x0"] + s["nx"] * s["res"], s["y0"], s["y0"] + s["ny"] * s["res"]]


def draw_walls(ax, s, solid):
    walls = np.where(solid == 1, 1.0, np.nan)
    ax.imshow(walls, origin="lower", extent=extent(s), cmap=ListedColormap(["black"]),
              interpolation="nearest")
    dyn = (solid == 2).astype(float)
    if dyn.any():
        xs = s["x0"] + (np.arange(s["nx"]) + 0.5) * s["res"]
        ys = s["y0"] + (np.arange(s["ny"]) + 0.5) * s["res"]
        ax.contour(xs, ys, dyn, levels=[0.5], colors="red", linewidths=1.0)


def visitation(d, title, s, vis, solid):
    colours = plt.get_cmap("turbo")(np.linspace(0.05, 0.95, 11))
    cmap = ListedColormap(colours)
    pct = vis * 100.0
    shown = np.where(vis >= 0, pct, np.nan)
    never = np.where(vis < 0, 1.0, np.nan)
    fig, ax = plt.subplots(figsize=(8, 7))
    ax.imshow(never, origin="lower", extent=extent(s), cmap=ListedColormap(["#d9d9d9"]),
              interpolation="nearest")
    ax.imshow(shown, origin="lower", extent=extent(s), cmap=cmap,
              norm=BoundaryNorm(BIN_EDGES, 11), interpolation="nearest")
    draw_walls(ax, s, solid)
    handles = [Patch(color=colours[i], label=BIN_LABELS[i]) for i in range(11)]
    handles.append(Patch(color="#d9d9d9", label="Never"))
    handles.append(Patch(color="black", label="wall"))
    if (solid == 2).any():
        handles.append(Patch(edgecolor="red", facecolor="none", label="dynamic box"))
    ax.legend(handles=handles, loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8)
    ax.set_title("%s\nshare of %d sessions each voxel was observed (z = %.2f m)"
                 % (title, s["sessions"], s["z"]), fontsize=9)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(d + "/visitation.png", dpi=110)
    plt.close(fig)


def probability(d, title, s, p, solid, name, what):
    fig, ax = plt.subplots(figsize=(8, 7))
    im = ax.imshow(p, origin="lower", extent=extent(s), cmap="viridis", vmin=0.0, vmax=1.0,
                   interpolation="nearest")
    draw_walls(ax, s, solid)
    fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04, label=name)
    ax.set_title("%s\n%s (z = %.2f m; blank: not applicable or unknown)" % (title, what, s["z"]),
                 fontsize=9)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal")
    fig.tight_layout()
    fig.savefig(d + "/" + name + ".png", dpi=110)
    plt.close(fig)


def main():
    d = sys.argv[1]
    title = sys.argv[2] if len(sys.argv) > 2 else d
    s, vis, solid, p_fo, p_of = load(d)
    visitation(d, title, s, vis, solid)
    probability(d, title, s, p_fo, solid, "p_fo", "P(free → occupied) of voxels last seen free")
    probability(d, title, s, p_of, solid, "p_of", "P(occupied → free) of voxels last seen occupied")


if __name__ == "__main__":
    main()
