"""Plot the planner's time and memory against N, before and after issue 9's redesign.

usage: python3 docs/exp/plot_planner.py planner-scaling.csv OUT  (writes OUT.svg and OUT.png)
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

rows = list(csv.DictReader(open(sys.argv[1])))
fig, axes = plt.subplots(1, 2, figsize=(9, 3.6), constrained_layout=True)
# Okabe-Ito colours: safe for colour-blind readers.
style = {"before": ("#E69F00", "o", "before issue 9"), "after": ("#0072B2", "s", "after")}
for planner, (colour, marker, label) in style.items():
    mine = [r for r in rows if r["planner"] == planner]
    n = [int(r["n"]) for r in mine]
    for ax, column in zip(axes, ["seconds", "max_rss_mb"]):
        ys = [float(r[column]) for r in mine]
        ax.plot(n, ys, color=colour, marker=marker, label=label)
        # Runs that stopped at a budget are drawn hollow: no plan, just the cost of trying.
        stopped = [(x, y) for x, y, r in zip(n, ys, mine) if r["status"] != "ok"]
        if stopped:
            ax.scatter(*zip(*stopped), s=90, facecolors="white", edgecolors=colour, zorder=3,
                       label=f"{label}: stopped, no plan")
for ax, ylabel in zip(axes, ["search time (s)", "peak memory (MB)"]):
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("contacts N")
    ax.set_ylabel(ylabel)
    ax.set_xticks([120, 240, 360, 720, 1440], labels=["120", "240", "360", "720", "1440"])
    ax.minorticks_off()
    ax.grid(True, which="major", alpha=0.3)
axes[0].set_title("360° plan, bundled part, µ = 0.3, no adhesion", fontsize=10, loc="left")
axes[1].legend(loc="upper left", fontsize=8, frameon=False)
for ext in ("svg", "png"):
    fig.savefig(f"{sys.argv[2]}.{ext}", dpi=150)
