#!/usr/bin/python3
"""Plots of `revisit mapping-experiment` (thesis Fig. 4.3-4.5 style).

usage: plot_mapping_experiment.py DIR
Reads DIR/errors.json and DIR/series/*.csv; writes DIR/plots/<cell>.png for every cell, plus
fig4_3.png, fig4_4.png, fig4_5.png when the cells they need were run (--table runs them all).
Estimates per session are solid, ground truth dashed.
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LAYERS = ["wall", "1F", "2F", "1B", "2B"]
COLORS = {"wall": "tab:red", "1F": "tab:blue", "2F": "tab:green", "1B": "tab:purple",
          "2B": "tab:orange"}


def load(out_dir):
    with open(os.path.join(out_dir, "errors.json")) as f:
        meta = json.load(f)
    cells = {}
    for cell in meta["cells"]:
        rows = list(csv.DictReader(open(os.path.join(out_dir, cell["series"]))))
        cell["rows"] = rows
        cells[(cell["preset"], round(cell["presence"], 2), round(cell["noise"], 2))] = cell
    return meta, cells


def series(cell, layer, key):
    s = [int(r["session"]) for r in cell["rows"]]
    return s, [float(r["%s_%s" % (layer, key)]) for r in cell["rows"]]


def draw(ax, cell, layers, key, title, label_suffix=""):
    for layer in layers:
        s, v = series(cell, layer, key)
        ax.plot(s, v, color=COLORS[layer], lw=1.2, label=layer + label_suffix)
    truths = {}
    for layer in layers:
        t = cell["layers"][layer]["truth_" + key]
        truths.setdefault(t, []).append(layer)
    for t, names in truths.items():
        ax.axhline(t, ls="--", color="k" if "wall" in names else "gray", lw=1,
                   label="gt " + ("wall" if "wall" in names else "free"))
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("session")
    ax.set_ylabel("probability")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)


def cell_figure(out_dir, cell):
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    name = "%s, P = %d%%, noise ratio %.2g" % (cell["preset"], round(cell["presence"] * 100),
                                              cell["noise"])
    draw(axes[0], cell, LAYERS, "p_fo", "free to occupied — " + name)
    draw(axes[1], cell, LAYERS, "p_of", "occupied to free — " + name)
    axes[1].legend(fontsize=7, loc="best")
    fig.tight_layout()
    path = os.path.join(out_dir, "plots", cell["id"] + ".png")
    fig.savefig(path, dpi=110)
    plt.close(fig)


def grid_figure(out_dir, file_name, title, panels):
    """panels: list of (row title, cell, layers)."""
    panels = [p for p in panels if p[1] is not None]
    if not panels:
        return
    fig, axes = plt.subplots(len(panels), 2, figsize=(10, 3.2 * len(panels)), squeeze=False)
    for i, (row, cell, layers) in enumerate(panels):
        draw(axes[i][0], cell, layers, "p_fo", "free to occupied — " + row)
        draw(axes[i][1], cell, layers, "p_of", "occupied to free — " + row)
        axes[i][1].legend(fontsize=7, loc="best")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out_dir, "plots", file_name), dpi=110)
    plt.close(fig)


def main():
    out_dir = sys.argv[1]
    os.makedirs(os.path.join(out_dir, "plots"), exist_ok=True)
    meta, cells = load(out_dir)
    for cell in cells.values():
        cell_figure(out_dir, cell)
    g = cells.get
    grid_figure(out_dir, "fig4_3.png", "Fig. 4.3: static wall (P = 100%), noise ratio 0.5",
                [("fast", g(("fast", 1.0, 0.5)), ["wall", "1F", "2F"]),
                 ("default", g(("default", 1.0, 0.5)), ["wall", "1F", "2F"])])
    grid_figure(out_dir, "fig4_4.png", "Fig. 4.4: dynamic wall (P = 50%), wall voxels",
                [("%s, noise %.1f" % (m, n), g((m, 0.5, n)), ["wall"])
                 for m in ("fast", "default") for n in (0.5, 1.0)])
    grid_figure(out_dir, "fig4_5.png",
                "Fig. 4.5: dynamic wall (P = 50%), surrounding layers, noise ratio 0.5",
                [("fast", g(("fast", 0.5, 0.5)), ["1F", "2F", "1B", "2B"]),
                 ("default", g(("default", 0.5, 0.5)), ["1F", "2F", "1B", "2B"])])


if __name__ == "__main__":
    main()
