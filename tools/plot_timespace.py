#!/usr/bin/env python3
"""Time-space diagram of a run directory: position over time for every vehicle, with each signal's
red / amber / green drawn as a bar at its position (as in the paper's figures), and what the CAV ego
planned (from plans.csv): the green windows its planner selected, the planned entering times, the
plan made when each signal came into V2I range drawn against the driven path, and where that
happened (the V2I-range onset). The measurement window's start and end are marked.

usage: plot_timespace.py RUN_DIR [--out NAME]
  reads  RUN_DIR/trajectories.csv, RUN_DIR/config.json, RUN_DIR/plans.csv (optional: CAV replans),
         RUN_DIR/tls_switches.xml (imported networks: the driven phases)
  writes RUN_DIR/NAME.png, RUN_DIR/NAME.svg and RUN_DIR/NAME.json (NAME: timespace), the JSON
         holding what was drawn: the selected windows (as drawn, overlapping ones joined, and every
         distinct one), the planned entering times (one replan per second), the V2I-range onsets,
         the planned paths and the measurement window.

Colours: the ego red whatever its kind, every other vehicle in its kind's colour, as sumo-gui
shows them (src/sim/network.cpp VehicleColor; the same palette as plot_run.py).

Several lanes (road.lanes > 1, an imported route with multi-lane edges, or a trajectories.csv lane
column above 0): one panel per lane side by side (lane 0 = rightmost first), each vehicle drawn in
the panel of the lane it is in, the signals in every panel, the ego's plan in those of its lanes;
the JSON adds the lane count, per lane the vehicles drawn there, and each vehicle's lane changes.
One lane: one panel, as before.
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
from matplotlib.patches import Patch, Rectangle  # noqa: E402

# One palette and one plans.csv reader for every figure (plot_run.py).
from plot_run import (EGO_COLOR, ENTRY_EVERY_S, KIND_COLOR, KIND_NAME, controller_view, lane_changes,  # noqa: E402
                      read_plans, run_lanes)

COLORS = {"G": "#2ca02c", "y": "#ffbf00", "r": "#d62728"}
WINDOW_COLOR = "#2ca02c"


def state_at(sig, t):
    into = (t - sig["green_onset_s"]) % sig["cycle_s"]
    if into < sig["green_s"]:
        return "G"
    if into < sig["green_s"] + sig["amber_s"]:
        return "y"
    return "r"


def draw_signal(ax, sig, t_end, label):
    # Phase boundaries from the first cycle start before t = 0 up to t_end.
    start = sig["green_onset_s"] - math.ceil(sig["green_onset_s"] / sig["cycle_s"]) * sig["cycle_s"]
    t = start
    while t < t_end:
        for state, dur in (("G", sig["green_s"]), ("y", sig["amber_s"]), ("r", sig["red_s"])):
            a, b = max(t, 0.0), min(t + dur, t_end)
            if b > a and dur > 0:
                ax.plot([a, b], [sig["position_m"]] * 2, color=COLORS[state], lw=4, solid_capstyle="butt")
            t += dur
    ax.text(t_end, sig["position_m"], " " + label, va="center", fontsize=8)


def read_switches(path):
    """{tls id: [(time_s, state string), ...]} from SUMO's SaveTLSSwitchStates output; {} if absent."""
    import xml.etree.ElementTree as ET

    out = defaultdict(list)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError):
        return {}
    for e in root.iter("tlsState"):
        out[e.get("id")].append((float(e.get("time")), e.get("state")))
    return out


def link_color(ch):
    if ch in "Gg":
        return COLORS["G"]
    if ch in "yY":
        return COLORS["y"]
    return COLORS["r"]


def draw_switches(ax, sig, switches, t_end):
    """Bars of the route link's driven state between recorded switches; False if none recorded."""
    k = sig["link_index"]
    drawn = False
    for i, (t, state) in enumerate(switches):
        b = min(switches[i + 1][0] if i + 1 < len(switches) else t_end, t_end)
        if k < len(state) and b > t:
            ax.plot([t, b], [sig["position_m"]] * 2, color=link_color(state[k]), lw=4, solid_capstyle="butt")
            drawn = True
    return drawn


def merged_windows(windows):
    """The selected windows of each signal with overlapping ones joined (the usable part of one green
    shifts slightly between replans: the onset margin is dropped once green, a committed window
    keeps its amber), as drawn."""
    out = []
    for w in sorted(windows, key=lambda w: (w["position_m"], w["start_s"])):
        last = out[-1] if out else None
        if last and last["signal"] == w["signal"] and w["start_s"] <= last["end_s"]:
            last["end_s"] = max(last["end_s"], w["end_s"])
        else:
            out.append(dict(w))
    return out


def in_lane(values, lanes, k):
    """`values` where the vehicle is in lane k, NaN elsewhere (matplotlib breaks the line there)."""
    return [v if lane == k else math.nan for v, lane in zip(values, lanes)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run_dir")
    ap.add_argument("--out", default="timespace", help="output name without extension (default timespace)")
    args = ap.parse_args()
    run_dir = args.run_dir
    with open(f"{run_dir}/config.json") as f:
        doc = json.load(f)
    cfg = dict(doc["scenario"], measurement_window=doc["derived"]["measurement_window"])
    tracks = defaultdict(lambda: ([], []))
    lanes = defaultdict(list)  # per vehicle, the lane of each sample (0 without a lane column)
    kinds = {}
    with open(f"{run_dir}/trajectories.csv") as f:
        for row in csv.DictReader(f):
            t, s = tracks[row["vehicle_id"]]
            t.append(float(row["time_s"]))
            s.append(float(row["s_m"]))
            lanes[row["vehicle_id"]].append(int(row["lane"]) if row.get("lane") not in (None, "") else 0)
            kinds[row["vehicle_id"]] = row["kind"]
    n_lanes = run_lanes(doc, {k for ls in lanes.values() for k in ls})
    t_end = max((max(t) for t, _ in tracks.values() if t), default=cfg["max_duration_s"])
    if n_lanes == 1:
        fig, ax = plt.subplots(figsize=(12, 7))
        axes = [ax]
    else:
        fig, axes = plt.subplots(1, n_lanes, figsize=(7 * n_lanes, 7), sharey=True)
        axes = list(axes)
    switches = read_switches(f"{run_dir}/tls_switches.xml") if "network" in cfg else {}

    # The measurement window: from the start signal's green until the ego reaches its end position.
    mw = cfg["measurement_window"]
    start_s, end_m = mw.get("start_s"), mw["end_position_m"]
    ego_t, ego_s = tracks.get("ego", ([], []))
    window_end_s = None
    if start_s is not None:
        window_end_s = next((t for t, s in zip(ego_t, ego_s) if t > start_s + 1e-9 and s >= end_m), None)

    # What the ego's planner did (plans.csv: CAV egos only).
    replans = read_plans(f"{run_dir}/plans.csv")
    windows, entries, onsets, paths = controller_view(replans)
    bands = merged_windows(windows)

    for lane, ax in enumerate(axes):
        if "network" in cfg:
            # An imported network: the programmes run in SUMO (static, actuated, switched during the
            # run), so the phases drawn are the driven ones SUMO recorded at every switch.
            for sig in doc["derived"]["corridor"]["signals"]:
                label = sig["id"] + (" (actuated)" if sig["actuated"] else "")
                if not draw_switches(ax, sig, switches.get(sig["id"], []), t_end):
                    ax.axhline(sig["position_m"], color="#d62728", ls="-", lw=0.8, alpha=0.6)
                ax.text(t_end, sig["position_m"], " " + label, va="center", fontsize=8)
        else:
            signals = [cfg["start_signal"]] + cfg["signals"]
            for sig in signals:
                draw_signal(ax, sig, t_end, sig["id"])
            ax.axhline(cfg["road"]["stop_sign_m"], color="k", ls=":", lw=1)
            ax.text(t_end, cfg["road"]["stop_sign_m"], " stop sign", va="center", fontsize=8)

        if start_s is not None:
            ax.axvline(start_s, color="grey", ls="--", lw=0.8)
        ax.axhline(end_m, color="grey", ls="-.", lw=0.8)
        if window_end_s is not None:
            ax.axvline(window_end_s, color="grey", ls="-.", lw=0.8)

        # One lane: every path whole; several: each panel the samples in its lane.
        def path(vid, s):
            return s if n_lanes == 1 else in_lane(s, lanes[vid], lane)

        for vid, (t, s) in tracks.items():
            if vid == "ego":
                continue
            ax.plot(t, path(vid, s), color=KIND_COLOR.get(kinds[vid], "#7f7f7f"), lw=0.9, alpha=0.8, zorder=2)
        if ego_t:
            ax.plot(ego_t, path("ego", ego_s), color=EGO_COLOR, lw=2.2, zorder=4)

        # The ego's plan in the panels of the lanes the ego drove in.
        if n_lanes > 1 and lane not in lanes["ego"]:
            continue
        for w in bands:
            ax.add_patch(Rectangle((w["start_s"], w["position_m"] - 14), min(w["end_s"], t_end) - w["start_s"], 28,
                                   facecolor=WINDOW_COLOR, alpha=0.25, edgecolor="#1a6b1a", lw=0.8, zorder=1))
        if entries:
            ax.scatter([e["t_enter_s"] for e in entries], [e["position_m"] for e in entries], marker="|", s=60,
                       color=EGO_COLOR, alpha=0.6, lw=1.0, zorder=5)
        for p in paths:
            ax.plot([q[0] for q in p["points"]], [q[1] for q in p["points"]], color=EGO_COLOR, ls=":", lw=1.1,
                    alpha=0.9, zorder=3)
        for o in onsets:
            ax.plot(o["time_s"], o["ego_s_m"], marker="v", ms=7, color=EGO_COLOR, mec="k", mew=0.6, zorder=6)
            left = o["time_s"] < 0.05 * t_end  # keep the label inside the axes
            ax.annotate(f"V2I {o['signal']}", (o["time_s"], o["ego_s_m"]), textcoords="offset points",
                        xytext=(4 if left else -4, 6), ha="left" if left else "right", fontsize=7, color="k")

    ax = axes[0]
    ego_kind = kinds.get("ego", "?")
    handles = [Line2D([], [], color=EGO_COLOR, lw=2.2, label=f"ego ({ego_kind.upper()})")]
    order = list(KIND_COLOR)
    present = sorted({kinds[v] for v in tracks if v != "ego"}, key=lambda k: order.index(k) if k in order else 99)
    handles += [Line2D([], [], color=KIND_COLOR.get(k, "#7f7f7f"), lw=1.0, label=KIND_NAME.get(k, k))
                for k in present]
    handles += [Line2D([], [], color=COLORS[c], lw=4, label=name)
                for c, name in (("G", "green"), ("y", "amber"), ("r", "red"))]
    if windows:
        handles.append(Patch(color=WINDOW_COLOR, alpha=0.25, label="selected window (usable part)"))
    if entries:
        handles.append(Line2D([], [], color=EGO_COLOR, marker="|", ls="", ms=9,
                              label=f"planned entering time (a replan per {ENTRY_EVERY_S:g} s)"))
    if paths:
        handles.append(Line2D([], [], color=EGO_COLOR, ls=":", lw=1.1, label="plan at each V2I onset"))
    if onsets:
        handles.append(Line2D([], [], color=EGO_COLOR, marker="v", mec="k", ls="", label="V2I-range onset"))
    handles.append(Line2D([], [], color="grey", ls="--", lw=0.8, label="window start (start signal green)"))
    handles.append(Line2D([], [], color="grey", ls="-.", lw=0.8, label="window end (position; ego's time)"))
    ax.legend(handles=handles, loc="upper left", fontsize=8, framealpha=0.9)
    ax.set_ylabel("position along route [m]")
    title = f"{cfg['name']}: time-space diagram (seed {cfg['seed']}, ego {ego_kind.upper()})"
    for lane, a in enumerate(axes):
        a.set_xlabel("time [s]")
        a.set_xlim(0, t_end * 1.06)
        a.grid(alpha=0.3)
        if n_lanes > 1:
            a.set_title(f"lane {lane}" + (" (rightmost)" if lane == 0 else ""))
    if n_lanes == 1:
        ax.set_title(title)
    else:
        fig.suptitle(title + ", one panel per lane")
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(f"{run_dir}/{args.out}.{ext}", dpi=110)
    drawn = {"ego_kind": ego_kind, "replans": len(replans),
             "measurement_window": {"start_s": start_s, "end_position_m": end_m, "ego_end_s": window_end_s},
             "windows": bands, "selected_windows": windows, "v2i_onsets": onsets, "planned_paths": paths, "entering_times": entries,
             "lanes": n_lanes}
    if n_lanes > 1:
        drawn["lane_panels"] = [{"lane": k, "vehicles": sorted((v for v in tracks if k in lanes[v]),
                                                               key=lambda v: (len(v), v))}
                                for k in range(n_lanes)]
        drawn["lane_changes"] = {v: lane_changes(ls) for v, ls in lanes.items()}
    with open(f"{run_dir}/{args.out}.json", "w") as f:
        json.dump(drawn, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
