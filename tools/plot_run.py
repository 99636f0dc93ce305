#!/usr/bin/env python3
"""Per-run panels: speed, acceleration, fuel rate and cumulative fuel of the ego (and of any chosen
vehicle) against time and against position, the measurement window shaded, every other vehicle
drawn thin in the colour of its kind for context (--no-context: without them). A CAV ego's planned
entering speeds (plans.csv, one replan per second) are drawn over its driven speed. The fuel-rate
axes are scaled to the highlighted vehicles, so a human's spike does not squash the ego's curve.

usage: plot_run.py RUN_DIR [--vehicle ID ...] [--out NAME] [--no-context]
  reads  RUN_DIR/trajectories.csv, RUN_DIR/config.json, RUN_DIR/plans.csv (optional)
  writes RUN_DIR/NAME.png and RUN_DIR/NAME.svg (NAME: run_panels), and RUN_DIR/NAME.json with the
         window fuel of each highlighted vehicle as integrated here (the same rectangle rule as the
         run's metrics, so it matches summary.json up to the CSV's rounding) and, for a CAV ego,
         "planned_vs_driven": per signal the entering speed planned at its V2I-range onset, the last
         one planned before the crossing, and the speed driven across the line; and
         under "ego" "fuel_rate_axis_gps", the fuel-rate panels' y range (from the highlighted vehicles).

Several lanes (road.lanes > 1, an imported route with multi-lane edges, or a trajectories.csv lane
column above 0): a fifth row shows each vehicle's lane (0 = rightmost) against time and position,
and NAME.json gives each highlighted vehicle's "lane_changes"; a one-lane run's panels are as before.

Cumulative fuel counts from the start of the measurement window (the start signal's first green)
until the vehicle reaches the window end (99% of the start signal -> stop sign distance); its end
value is the vehicle's fuel_midsuv_g in summary.json.
"""
import argparse
import csv
import json
import math
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

# The vehicle colours of the generated routes file (src/sim/network.cpp VehicleColor), as sumo-gui shows them.
KIND_COLOR = {"hv": "#0072b2", "av": "#e69f00", "cav": "#009e73", "cav-q": "#56b4e9", "cav-fuel": "#f0e442",
              "glosa": "#cc79a7"}
KIND_NAME = {"hv": "HV (human, W99)", "av": "AV (MPC car-following)", "cav": "CAV (eco-speed planner)",
             "cav-q": "CAV-Q (queue-aware entering times)",
             "cav-fuel": "CAV-fuel (fuel-aware timing)", "glosa": "glosa (W99 + SUMO device.glosa)"}
EGO_COLOR = "#e41a1c"
CHOSEN_STYLES = ["--", "-.", ":"]
ENTRY_EVERY_S = 1.0  # planned entering times drawn (and listed) for one replan per second


# The replan log plans.csv (docs/watching-and-reopening.md), read here for both figures.
def num(text):
    return float(text) if text not in ("", None) else None


def read_plans(path, vehicle="ego"):
    """The replans of `vehicle` in plans.csv, in time order: [{time_s, s_m, source, points: [...]}]."""
    replans = []
    try:
        f = open(path)
    except OSError:
        return replans
    with f:
        for row in csv.DictReader(f):
            if row["vehicle_id"] != vehicle:
                continue
            t = float(row["time_s"])
            if not replans or replans[-1]["time_s"] != t:
                replans.append({"time_s": t, "s_m": float(row["s_m"]), "source": row["source"],
                                "final_time_s": num(row["final_time_s"]), "points": []})
            replans[-1]["points"].append({
                "kind": row["point_kind"], "signal": row["signal_id"], "position_m": float(row["point_m"]),
                "window_start_s": num(row["window_start_s"]), "window_end_s": num(row["window_end_s"]),
                "t_enter_s": num(row["t_enter_s"]), "v_enter_mps": num(row["v_enter_mps"])})
    return replans


def controller_view(replans):
    """What the diagram draws of the ego's plans: distinct selected windows per signal, planned
    entering times (one replan per ENTRY_EVERY_S), the V2I-range onset of each signal (the first
    replan whose horizon holds it) and the plan made then."""
    windows, seen = [], set()
    entries, onsets, paths = [], [], []
    next_entry_t = -math.inf
    for rp in replans:
        sampled = rp["time_s"] >= next_entry_t - 1e-9
        if sampled:
            next_entry_t = rp["time_s"] + ENTRY_EVERY_S
        new_signal = False
        for p in rp["points"]:
            if p["kind"] != "signal":
                continue
            key = (p["signal"], round(p["window_start_s"], 1), round(p["window_end_s"], 1))
            if key not in seen:
                seen.add(key)
                windows.append({"signal": p["signal"], "position_m": p["position_m"],
                                "start_s": p["window_start_s"], "end_s": p["window_end_s"]})
            if p["signal"] not in {o["signal"] for o in onsets}:
                onsets.append({"signal": p["signal"], "signal_position_m": p["position_m"],
                               "time_s": rp["time_s"], "ego_s_m": rp["s_m"]})
                new_signal = True
            if sampled and p["t_enter_s"] is not None:
                entries.append({"replan_s": rp["time_s"], "signal": p["signal"], "position_m": p["position_m"],
                                "t_enter_s": p["t_enter_s"], "v_enter_mps": p["v_enter_mps"]})
        if new_signal and all(p["t_enter_s"] is not None for p in rp["points"]):
            path = [(rp["time_s"], rp["s_m"])] + [(p["t_enter_s"], p["position_m"]) for p in rp["points"]]
            paths.append({"replan_s": rp["time_s"], "points": [[round(t, 3), round(s, 3)] for t, s in path]})
    return windows, entries, onsets, paths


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
            r["lane"].append(int(row["lane"]) if row.get("lane") not in (None, "") else 0)
            kinds[row["vehicle_id"]] = row["kind"]
    cfg["lanes"] = run_lanes(doc, {k for r in rows.values() for k in r["lane"]})
    return cfg, rows, kinds


def run_lanes(doc, lanes_seen):
    """Lanes of the run: the scenario's road.lanes (generated), the route's widest edge (imported),
    or more when trajectories.csv shows a higher lane index."""
    n = doc.get("scenario", {}).get("road", {}).get("lanes", 1) or 1
    corridor = doc.get("derived", {}).get("corridor") or {}
    if corridor.get("imported"):
        n = max([n] + [e.get("lanes", 1) for e in corridor.get("edges", [])])
    return max([n] + [k + 1 for k in lanes_seen])


def lane_changes(lanes):
    return sum(a != b for a, b in zip(lanes, lanes[1:]))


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


def planned_vs_driven(replans, entries, onsets, ego):
    """Per signal the ego saw: the entering speed planned at its V2I onset, the last planned before
    the crossing, and the driven speed at the line (the first sample at or past it)."""
    out = []
    for o in onsets:
        pos = o["signal_position_m"]
        at_onset = last = None
        for rp in replans:
            for p in rp["points"]:
                if p["kind"] == "signal" and p["position_m"] == pos and p["v_enter_mps"] is not None:
                    if at_onset is None and rp["time_s"] >= o["time_s"]:
                        at_onset = p["v_enter_mps"]
                    last = p["v_enter_mps"]
        driven = next((v for s, v in zip(ego["s"], ego["v"]) if s >= pos), None)
        out.append({"signal": o["signal"], "planned_at_onset_mps": at_onset, "planned_last_mps": last,
                    "driven_mps": driven})
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--vehicle", action="append", default=[], help="also highlight this vehicle id (repeatable)")
    ap.add_argument("--out", default="run_panels", help="output name without extension (default run_panels)")
    ap.add_argument("--no-context", action="store_true", help="draw only the highlighted vehicles")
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

    n_lanes = cfg["lanes"]
    if n_lanes == 1:
        fig, axes = plt.subplots(4, 2, figsize=(13, 11), sharex="col")
    else:  # a fifth row: the lanes
        fig, axes = plt.subplots(5, 2, figsize=(13, 13), sharex="col",
                                 gridspec_kw={"height_ratios": [1, 1, 1, 1, 0.6]})
    quantities = [("v", "speed [m/s]"), ("a", "acceleration [m/s²]"), ("f", "fuel rate (MidSUV) [g/s]"),
                  ("cum", "cumulative fuel in window [g]")]
    cums, ends = {}, {}
    for vid, r in rows.items():
        cums[vid], ends[vid] = window_fuel(r, start_s, end_m, step_s)
    # Context first (thin, kind colour), then the highlighted vehicles on top.
    order = ([] if args.no_context else [v for v in rows if v not in highlighted]) + highlighted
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
        if n_lanes > 1:
            axes[4][0].step(r["t"], r["lane"], where="post", **style)
            axes[4][1].step(r["s"], r["lane"], where="post", **style)

    # Fuel rate scaled to the highlighted vehicles (context lines beyond it are clipped).
    f_hi = max(max(rows[v]["f"], default=0.0) for v in highlighted)
    f_lo = min(min(rows[v]["f"], default=0.0) for v in highlighted)
    fuel_ylim = (min(0.0, f_lo) - 0.05 * max(f_hi, 1e-3), 1.1 * max(f_hi, 1e-3))
    for ax in axes[2]:
        ax.set_ylim(*fuel_ylim)

    # What a CAV ego planned: entering speeds at each signal, one replan per second.
    replans = read_plans(f"{args.run_dir}/plans.csv")
    _, entries, onsets, _ = controller_view(replans)
    if entries:
        for ax, key in ((axes[0][0], "t_enter_s"), (axes[0][1], "position_m")):
            ax.scatter([e[key] for e in entries], [e["v_enter_mps"] for e in entries], marker="o", s=12,
                       facecolors="none", edgecolors=EGO_COLOR, lw=0.7, alpha=0.7, zorder=5)

    ego_end = ends["ego"]
    for row, (_, label) in enumerate(quantities):
        ax_t, ax_s = axes[row]
        ax_t.axvspan(start_s, ego_end if ego_end is not None else max(rows["ego"]["t"]), color="0.92", zorder=0)
        ax_s.axvspan(start_m, end_m, color="0.92", zorder=0)
        ax_t.set_ylabel(label)
        for ax in (ax_t, ax_s):
            ax.grid(alpha=0.3)
    if n_lanes > 1:
        ax_t, ax_s = axes[4]
        ax_t.axvspan(start_s, ego_end if ego_end is not None else max(rows["ego"]["t"]), color="0.92", zorder=0)
        ax_s.axvspan(start_m, end_m, color="0.92", zorder=0)
        ax_t.set_ylabel("lane (0 = rightmost)")
        for ax in (ax_t, ax_s):
            ax.set_yticks(range(n_lanes))
            ax.set_ylim(-0.4, n_lanes - 0.6)
            ax.grid(alpha=0.3)
    axes[-1][0].set_xlabel("time [s]")
    axes[-1][1].set_xlabel("position along route [m]")
    axes[0][0].set_title("against time (shaded: ego's measurement window)")
    axes[0][1].set_title("against position (shaded: start signal -> window end)")

    summary = {}
    for vid in highlighted:
        total = cums[vid][-1] if cums[vid] else 0.0
        summary[vid] = {"kind": kinds[vid], "window_fuel_midsuv_g": round(total, 4),
                        "window_complete": ends[vid] is not None}
        if n_lanes > 1:
            summary[vid]["lane_changes"] = lane_changes(rows[vid]["lane"])
    ego_kind = kinds["ego"]
    planned = planned_vs_driven(replans, entries, onsets, rows["ego"])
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
    if entries:
        handles.append(Line2D([], [], color=EGO_COLOR, marker="o", mfc="none", ls="", ms=5,
                              label="ego's planned entering speed (plans.csv, a replan per second)"))
    handles.append(Patch(color="0.92", label="measurement window"))
    fig.legend(handles=handles, loc="lower center", ncol=3, fontsize=9, frameon=False)
    fig.suptitle(f"{cfg['name']}: seed {cfg['seed']}, ego {ego_kind.upper()} (simulated)")
    fig.tight_layout(rect=(0, 0.06, 1, 0.97))
    for ext in ("png", "svg"):
        fig.savefig(f"{args.run_dir}/{args.out}.{ext}", dpi=110)
    if planned:
        summary["ego"]["planned_vs_driven"] = planned
    summary["ego"]["fuel_rate_axis_gps"] = [round(y, 4) for y in fuel_ylim]
    with open(f"{args.run_dir}/{args.out}.json", "w") as f:
        json.dump(summary, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main()
