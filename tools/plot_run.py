#!/usr/bin/env python3
"""Per-run panels: speed, acceleration, fuel rate and cumulative fuel of the ego (and of any chosen
vehicle) against time and against position, the measurement window shaded, every other vehicle
drawn thin in the colour of its kind for context.

usage: plot_run.py RUN_DIR [--vehicle ID ...] [--out NAME]
  reads  RUN_DIR/trajectories.csv, RUN_DIR/config.json
  writes RUN_DIR/NAME.png and RUN_DIR/NAME.svg (NAME: run_panels), and RUN_DIR/NAME.json with the
         window fuel of each highlighted vehicle as integrated here (the same rectangle rule as the
         run's metrics, so it matches summary.json up to the CSV's rounding).

Cumulative fuel counts from the start of the measurement window (the start signal's first green)
until the vehicle reaches the window end (99% of the start signal -> stop sign distance); its end
value is the vehicle's fuel_midsuv_g in summary.json.
"""
import argparse
import csv
import json
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

# The vehicle colours of the generated routes file (src/sim/network.cpp VehicleColor), as sumo-gui shows them.
KIND_COLOR = {"hv": "#0072b2", "av": "#e69f00", "cav": "#009e73", "cav-q": "#56b4e9", "glosa": "#cc79a7"}
KIND_NAME = {"hv": "HV (human, W99)", "av": "AV (MPC car-following)", "cav": "CAV (eco-speed planner)",
             "cav-q": "CAV-Q (queue-aware entering times)", "glosa": "glosa (W99 + SUMO device.glosa)"}
EGO_COLOR = "#e41a1c"
CHOSEN_STYLES = ["--", "-.", ":"]


def load(run_dir):
    with open(f"{run_dir}/config.json") as f:
        doc = json.load(f)
    cfg = dict(doc["scenario"], measurement_window=doc["derived"]["measurement_window"],
               corridor=doc["derived"].get("corridor"))
    rows = defaultdict(lambda: defaultdict(list))
    kinds = {}
    with open(f"{run_dir}/trajectories.csv") as f:
        for row in csv.DictReader(f):
            r = rows[row["vehicle_id"]]
            r["t"].append(float(row["time_s"]))
            r["s"].append(float(row["s_m"]))
            r["v"].append(float(row["speed_mps"]))
            r["a"].append(float(row["accel_mps2"]))
            r["f"].append(float(row["fuel_midsuv_gps"]))
            kinds[row["vehicle_id"]] = row["kind"]
    return cfg, rows, kinds


def window_fuel(r, start_s, end_m, step_s):
    """Cumulative MidSUV fuel [g] per sample, counted as the run's metrics do; and the window end time."""
    cum, total, end_t, done = [], 0.0, None, False
    for t, s, f in zip(r["t"], r["s"], r["f"]):
        if not done and t > start_s + 1e-9:
            total += f * step_s
            if s >= end_m:
                done, end_t = True, t
        cum.append(total)
    return cum, end_t


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--vehicle", action="append", default=[], help="also highlight this vehicle id (repeatable)")
    ap.add_argument("--out", default="run_panels", help="output name without extension (default run_panels)")
    args = ap.parse_args()
    cfg, rows, kinds = load(args.run_dir)
    if "ego" not in rows:
        raise SystemExit(f"{args.run_dir}/trajectories.csv has no ego rows")
    for vid in args.vehicle:
        if vid not in rows:
            raise SystemExit(f"--vehicle {vid}: no such vehicle in {args.run_dir}/trajectories.csv "
                             f"(ids: {', '.join(sorted(rows, key=lambda k: (len(k), k)))})")
    start_s = cfg["measurement_window"]["start_s"]
    end_m = cfg["measurement_window"]["end_position_m"]
    if "network" in cfg:  # imported: the route's first signal plays the start signal
        start_m = cfg["corridor"]["signals"][0]["position_m"]
    else:
        start_m = cfg["start_signal"]["position_m"]
    step_s = cfg["step_ms"] / 1000.0
    highlighted = ["ego"] + [v for v in args.vehicle if v != "ego"]

    fig, axes = plt.subplots(4, 2, figsize=(13, 11), sharex="col")
    quantities = [("v", "speed [m/s]"), ("a", "acceleration [m/s²]"), ("f", "fuel rate (MidSUV) [g/s]"),
                  ("cum", "cumulative fuel in window [g]")]
    cums, ends = {}, {}
    for vid, r in rows.items():
        cums[vid], ends[vid] = window_fuel(r, start_s, end_m, step_s)
    # Context first (thin, kind colour), then the highlighted vehicles on top.
    order = [v for v in rows if v not in highlighted] + highlighted
    for vid in order:
        r = rows[vid]
        series = {"v": r["v"], "a": r["a"], "f": r["f"], "cum": cums[vid]}
        if vid == "ego":
            style = dict(color=EGO_COLOR, lw=1.8, zorder=4)
        elif vid in highlighted:
            ls = CHOSEN_STYLES[(highlighted.index(vid) - 1) % len(CHOSEN_STYLES)]
            style = dict(color=KIND_COLOR.get(kinds[vid], "k"), lw=1.6, ls=ls, zorder=3)
        else:
            style = dict(color=KIND_COLOR.get(kinds[vid], "grey"), lw=0.6, alpha=0.35, zorder=1)
        for row, (key, _) in enumerate(quantities):
            axes[row][0].plot(r["t"], series[key], **style)
            axes[row][1].plot(r["s"], series[key], **style)

    ego_end = ends["ego"]
    for row, (_, label) in enumerate(quantities):
        ax_t, ax_s = axes[row]
        ax_t.axvspan(start_s, ego_end if ego_end is not None else max(rows["ego"]["t"]), color="0.92", zorder=0)
        ax_s.axvspan(start_m, end_m, color="0.92", zorder=0)
        ax_t.set_ylabel(label)
        for ax in (ax_t, ax_s):
            ax.grid(alpha=0.3)
    axes[3][0].set_xlabel("time [s]")
    axes[3][1].set_xlabel("position along route [m]")
    axes[0][0].set_title("against time (shaded: ego's measurement window)")
    axes[0][1].set_title("against position (shaded: start signal -> window end)")

    summary = {}
    for vid in highlighted:
        total = cums[vid][-1] if cums[vid] else 0.0
        summary[vid] = {"kind": kinds[vid], "window_fuel_midsuv_g": round(total, 4),
                        "window_complete": ends[vid] is not None}
    ego_kind = kinds["ego"]
    handles = [Line2D([], [], color=EGO_COLOR, lw=1.8,
                      label=f"ego ({ego_kind.upper()}), window fuel {summary['ego']['window_fuel_midsuv_g']:.1f} g")]
    for vid in highlighted[1:]:
        ls = CHOSEN_STYLES[(highlighted.index(vid) - 1) % len(CHOSEN_STYLES)]
        handles.append(Line2D([], [], color=KIND_COLOR.get(kinds[vid], "k"), lw=1.6, ls=ls,
                              label=f"vehicle {vid} ({kinds[vid].upper()}), "
                                    f"window fuel {summary[vid]['window_fuel_midsuv_g']:.1f} g"))
    order = list(KIND_COLOR)
    present = sorted({kinds[v] for v in rows if v != "ego"}, key=lambda k: order.index(k) if k in order else 99)
    handles += [Line2D([], [], color=KIND_COLOR.get(k, "grey"), lw=1.0, alpha=0.6, label=KIND_NAME.get(k, k))
                for k in present]
    handles.append(Patch(color="0.92", label="measurement window"))
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=9, frameon=False)
    fig.suptitle(f"{cfg['name']}: seed {cfg['seed']}, ego {ego_kind.upper()} (simulated)")
    fig.tight_layout(rect=(0, 0.06, 1, 0.97))
    for ext in ("png", "svg"):
        fig.savefig(f"{args.run_dir}/{args.out}.{ext}", dpi=110)
    with open(f"{args.run_dir}/{args.out}.json", "w") as f:
        json.dump(summary, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
