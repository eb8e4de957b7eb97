#!/usr/bin/python3
"""Plots `shade trade`'s measurements: RMSE against render time, log-log, one
panel per study, each point labelled and each study's Pareto front drawn.
Usage: /usr/bin/python3 scripts/pictures/plot_trade.py out/trade/trade.json docs/images/trade.png
"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

source, target = sys.argv[1], sys.argv[2]
data = json.load(open(source))
points = [p for p in data["points"] if p["rmse"] > 0]
studies = ["mesh_sphere", "mesh_torus", "model", "samples", "specular", "pow"]
titles = {"mesh_sphere": "sphere: shading mode × mesh density (16 spp)", "mesh_torus": "torus: shading mode × mesh density (16 spp)",
          "samples": "samples per pixel (finest sphere)", "specular": "specular model (64 spp)",
          "model": "a real model: shading mode (16 spp)", "pow": "exact pow (scalar) vs fast pow (SIMD), 64 spp"}
colours = {"flat": "tab:red", "gouraud": "tab:orange", "phong": "tab:blue"}

studies = [s for s in studies if any(p["study"] == s for p in points)]
fig, axes = plt.subplots(2, 3, figsize=(16, 9))
for ax in axes.flat[len(studies):]:
    ax.axis("off")
for ax, study in zip(axes.flat, studies):
    group = [p for p in points if p["study"] == study]
    for p in group:
        mode = p["label"].split()[0]
        ax.scatter(p["time_ms"], p["rmse"], s=36, color=colours.get(mode, "tab:green"),
                   edgecolor="black" if p["pareto"] else "none", linewidth=1.2, zorder=3)
        ax.annotate(p["label"].replace("sphere ", "").replace("torus ", "").replace(" Duck", ""), (p["time_ms"], p["rmse"]), fontsize=7,
                    xytext=(4, 3), textcoords="offset points")
    front = sorted((p for p in group if p["pareto"]), key=lambda p: p["time_ms"])
    if len(front) > 1:
        ax.plot([p["time_ms"] for p in front], [p["rmse"] for p in front], color="black", linewidth=1, zorder=2, label="Pareto front")
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_title(titles[study], fontsize=10)
    ax.set_xlabel("render time (ms)")
    ax.set_ylabel("RMSE vs float64 reference (linear)")
    ax.grid(True, which="both", alpha=0.3)
fit = data["blinn_exponent_fit"]
fig.suptitle("shade trade: error against time (flat red, Gouraud orange, Phong blue; black rim: on the Pareto front)\n"
             "Blinn matching Phong: best e' = %.2f·e (RMSE %.2g); e' = 4e: RMSE %.2g"
             % (fit["best_factor"], fit["best_rmse"], fit["factor_4_rmse"]), fontsize=10)
fig.tight_layout()
fig.savefig(target, dpi=90)
print("wrote", target)
