#!/usr/bin/env python3
"""Plots of the planner-only regression case written by `ecovil plan --out DIR`.

Reads DIR/plan.json and DIR/plan_trajectory.csv, writes (PNG and SVG, the phase colours of
tools/plot_timespace.py)
  DIR/plan_time_space.png  position over time over the signal phases, one panel per tuning, with the
                           selected (usable) green windows and the E4 feasible windows shaded
  DIR/plan_speed.png       speed over position for the four tunings
Exit code 3 if matplotlib is missing (the command then warns and carries on).
"""
import argparse
import csv
import json
import math
import os
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--dir", required=True, help="output directory of `ecovil plan`")
    args = ap.parse_args()
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Patch, Rectangle
        from matplotlib.lines import Line2D
    except ImportError as e:
        print(f"plot_plan.py: matplotlib not available ({e})", file=sys.stderr)
        return 3

    with open(os.path.join(args.dir, "plan.json")) as f:
        doc = json.load(f)
    traj = {}
    with open(os.path.join(args.dir, "plan_trajectory.csv")) as f:
        for row in csv.DictReader(f):
            k = int(row["tuning"])
            traj.setdefault(k, {"t": [], "s": [], "v": []})
            traj[k]["t"].append(float(row["t_s"]))
            traj[k]["s"].append(float(row["s_m"]))
            traj[k]["v"].append(float(row["v_mps"]))

    route = doc["route"]
    tunings = doc["tunings"]
    t_end = max([max(traj[k]["t"]) for k in traj] + [100.0]) + 10.0
    colors = ["tab:blue", "tab:orange", "tab:purple", "tab:brown"]
    band = 14.0  # half height [m] of a signal's phase bar

    def phases(sig):
        """(start, end, colour) of the signal's phases over [0, t_end]."""
        out = []
        cyc, g, gr, am = sig["cycle_s"], sig["green_onset_s"], sig["green_s"], sig["amber_s"]
        k0 = math.floor((0.0 - g) / cyc) - 1
        k = k0
        while g + k * cyc < t_end:
            on = g + k * cyc
            out.append((on, on + gr, "#2ca02c"))
            out.append((on + gr, on + gr + am, "#ffbf00"))
            out.append((on + gr + am, on + cyc, "#d62728"))
            k += 1
        return [(max(a, 0.0), min(b, t_end), c) for a, b, c in out if b > 0.0 and a < t_end]

    # 1. Position over time, one panel per tuning.
    n = len(tunings)
    cols = 2
    rows = (n + 1) // 2
    fig, axes = plt.subplots(rows, cols, figsize=(13, 4.2 * rows), sharex=True, sharey=True, squeeze=False)
    for idx, tu in enumerate(tunings):
        ax = axes[idx // cols][idx % cols]
        for sig in route["signals"]:
            y = sig["position_m"]
            for a, b, c in phases(sig):
                ax.add_patch(Rectangle((a, y - 3.0), b - a, 6.0, color=c, lw=0, zorder=1))
        for i, e in enumerate(tu["signals"]):
            y = e["position_m"]
            lo, hi = e["selected_window_s"]
            ax.add_patch(Rectangle((lo, y - band), hi - lo, 2 * band, facecolor="#9be39b", alpha=0.45, lw=0,
                                   zorder=2))
            flo, fhi = e["feasible_window_s"]
            ax.add_patch(Rectangle((flo, y - band), max(fhi - flo, 0.05), 2 * band, facecolor="none",
                                   edgecolor="#1b7a1b", hatch="////", lw=1.0, zorder=3))
            ax.plot([e["t_enter_s"]], [y], "o", color="k", ms=4, zorder=5)
        if idx in traj:
            ax.plot(traj[idx]["t"], traj[idx]["s"], color=colors[idx % 4], lw=2, zorder=4)
        ax.axhline(route["stop_sign_m"], color="k", lw=1.5, ls="--")
        end = tu["end_point"][0]
        ax.plot([end["t_enter_s"]], [end["position_m"]], "s", color="k", ms=5, zorder=5)
        ax.set_title(f"r_des={tu['r_des']}, dt_des={tu['dt_des_s']:g} s, dt_fea={tu['dt_fea_s']:g} s "
                     f"({tu['label']}): {tu['status']}, J={tu['cost_m2ps3']:.2f}, t_f={tu['arrival_time_s']:.1f} s",
                     fontsize=8)
        ax.set_xlim(0, t_end)
        ax.set_ylim(-20, route["stop_sign_m"] + 40)
        ax.grid(alpha=0.3)
        if idx % cols == 0:
            ax.set_ylabel("position s [m]")
        if idx // cols == rows - 1:
            ax.set_xlabel("time t [s]")
    for j in range(n, rows * cols):
        axes[j // cols][j % cols].axis("off")
    handles = [Patch(color="#2ca02c", label="green"), Patch(color="#ffbf00", label="amber"),
               Patch(color="#d62728", label="red"),
               Patch(facecolor="#9be39b", alpha=0.45, label="selected green window (usable part)"),
               Patch(facecolor="none", edgecolor="#1b7a1b", hatch="////", label="feasible window (E4)"),
               Line2D([], [], marker="o", ls="", color="k", label="entering time"),
               Line2D([], [], ls="--", color="k", label="stop sign")]
    fig.legend(handles=handles, loc="lower center", ncol=7, fontsize=8)
    fig.suptitle("Eco-speed planner from rest, synthetic route (planner only)")
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(args.dir, "plan_time_space." + ext), dpi=110)
    plt.close(fig)

    # 2. Speed over position.
    fig, ax = plt.subplots(figsize=(10, 4.5))
    for idx, tu in enumerate(tunings):
        if idx not in traj:
            continue
        ax.plot(traj[idx]["s"], traj[idx]["v"], color=colors[idx % 4], lw=2,
                label=f"({tu['r_des']}, {tu['dt_des_s']:g}, {tu['dt_fea_s']:g}) {tu['label']}"
                      + ("" if tu["status"] == "solved" else f" [{tu['status']}]"))
    for sig in route["signals"]:
        ax.axvline(sig["position_m"], color="gray", ls=":", lw=1)
    ax.axvline(route["stop_sign_m"], color="k", ls="--", lw=1.2)
    ax.axhline(route["speed_limit_mps"], color="r", ls="--", lw=1, label="speed limit")
    ax.set_xlabel("position s [m]")
    ax.set_ylabel("speed v [m/s]")
    ax.set_ylim(0, route["speed_limit_mps"] * 1.15)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, title="(r_des, dt_des, dt_fea)", title_fontsize=8)
    ax.set_title("Planned speed over position (signals dotted, stop sign dashed)")
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(args.dir, "plan_speed." + ext), dpi=110)
    plt.close(fig)
    print(f"wrote {args.dir}/plan_time_space.png, {args.dir}/plan_speed.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
