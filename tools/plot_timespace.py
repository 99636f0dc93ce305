#!/usr/bin/env python3
"""Time-space diagram of a run directory: position over time for every vehicle, with each signal's
red / amber / green drawn as a bar at its position (as in the paper's figures).

usage: plot_timespace.py RUN_DIR   (reads trajectories.csv and config.json, writes timespace.png)
"""
import csv
import json
import math
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLORS = {"G": "#2ca02c", "y": "#ffbf00", "r": "#d62728"}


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


def main():
    run_dir = sys.argv[1]
    with open(f"{run_dir}/config.json") as f:
        doc = json.load(f)
    cfg = dict(doc["scenario"], measurement_window=doc["derived"]["measurement_window"])
    tracks = defaultdict(lambda: ([], []))
    kinds = {}
    with open(f"{run_dir}/trajectories.csv") as f:
        for row in csv.DictReader(f):
            t, s = tracks[row["vehicle_id"]]
            t.append(float(row["time_s"]))
            s.append(float(row["s_m"]))
            kinds[row["vehicle_id"]] = row["kind"]
    t_end = max((max(t) for t, _ in tracks.values() if t), default=cfg["max_duration_s"])
    fig, ax = plt.subplots(figsize=(11, 6.5))
    if "network" in cfg:
        # An imported network: the programmes run in SUMO (static, actuated, switched during the
        # run), so the phases drawn are the driven ones SUMO recorded at every switch.
        switches = read_switches(f"{run_dir}/tls_switches.xml")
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
    ax.axvline(cfg["measurement_window"]["start_s"], color="grey", ls="--", lw=0.8)
    for vid, (t, s) in tracks.items():
        ego = vid == "ego"
        kind = kinds[vid]
        color = "#1f77b4" if ego else ("#9467bd" if kind != "hv" else "#7f7f7f")
        ax.plot(t, s, color=color, lw=2.2 if ego else 0.9, label="ego (" + kind + ")" if ego else None, zorder=3 if ego else 2)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("position along route [m]")
    ax.set_title(f"{cfg['name']}: time-space diagram (seed {cfg['seed']}, grey: HV, purple: AV/CAV)")
    ax.set_xlim(0, t_end * 1.06)
    ax.legend(loc="upper left")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(f"{run_dir}/timespace.png", dpi=110)


if __name__ == "__main__":
    main()
