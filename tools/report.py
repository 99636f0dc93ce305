#!/usr/bin/env python3
"""Report of an experiment-matrix sweep (SCENARIOS.md "Experiment matrix"; `ecovil sweep`).

usage: report.py SWEEP_DIR

Reads SWEEP_DIR/runs.csv, vehicles.csv and sweep.json; writes SWEEP_DIR/report/ with CSV tables,
PNG figures and report.md. Every comparison is given under both fuel models (MidSUV and SUMO's),
as mean and spread (std, min, max) over seeds, paired by seed (same seed = same human drivers).
Baseline: HV ego behind all-human traffic. Runs that fail integrity are listed, never dropped; the
comparisons use only runs whose integrity is ok and say how many seeds went into each number.
"""
import csv
import json
import math
import os
import shutil
import sys
from collections import defaultdict

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MODELS = [("midsuv", "MidSUV"), ("sumo", "SUMO")]
EGO_ORDER = {"hv": 0, "av": 1, "cav": 2}


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def fnum(s):
    try:
        return float(s)
    except (TypeError, ValueError):
        return math.nan


def range_key(r):
    return -1.0 if r == "n/a" else float(r)


def stats(values):
    v = np.array([x for x in values if not math.isnan(x)], dtype=float)
    if v.size == 0:
        return {"n": 0, "mean": math.nan, "std": math.nan, "min": math.nan, "max": math.nan}
    return {"n": int(v.size), "mean": float(v.mean()), "std": float(v.std(ddof=1)) if v.size > 1 else 0.0,
            "min": float(v.min()), "max": float(v.max())}


def fmt(s, digits=1, unit=""):
    if s["n"] == 0:
        return "–"
    return f"{s['mean']:.{digits}f}{unit} ± {s['std']:.{digits}f} [{s['min']:.{digits}f}, {s['max']:.{digits}f}]"


def saving_pct(base, x):
    return 100.0 * (base - x) / base if base > 0 else math.nan


class Sweep:
    def __init__(self, d):
        self.dir = d
        self.runs = read_csv(os.path.join(d, "runs.csv"))
        self.vehicles = read_csv(os.path.join(d, "vehicles.csv"))
        with open(os.path.join(d, "sweep.json")) as f:
            self.meta = json.load(f)
        self.ok = {}  # (route, traffic, ego, range, seed) -> run row, integrity ok only
        for r in self.runs:
            if r["status"] == "ok":
                self.ok[(r["route"], r["traffic"], r["ego_controller"], r["v2i_range_m"], int(r["seed"]))] = r
        self.veh = defaultdict(dict)  # run_id -> vehicle id -> row
        for v in self.vehicles:
            self.veh[v["run_id"]][v["vehicle_id"]] = v
        traffic = self.meta["matrix"]["traffic"]
        self.traffic = [t["name"] for t in traffic]
        baseline = [t["name"] for t in traffic if not t["automated_ids"]]
        self.baseline_traffic = baseline[0] if baseline else None
        self.routes = [r["name"] for r in self.meta["matrix"]["routes"]]
        self.seeds = self.meta["matrix"]["seeds"]
        self.ranges = [("%g" % x) for x in self.meta["matrix"]["v2i_ranges_m"]]

    def configs(self, route):
        """(traffic, ego, range) combinations present in runs.csv for a route, in matrix order."""
        seen = []
        for r in self.runs:
            if r["route"] != route:
                continue
            k = (r["traffic"], r["ego_controller"], r["v2i_range_m"])
            if k not in seen:
                seen.append(k)
        return sorted(seen, key=lambda k: (self.traffic.index(k[0]), EGO_ORDER.get(k[1], 9), range_key(k[2])))

    def paired(self, route, a, b, field):
        """Per seed: (a value, b value) where both runs are ok. a/b = (traffic, ego, range)."""
        out = []
        for s in self.seeds:
            ra, rb = self.ok.get((route,) + a + (s,)), self.ok.get((route,) + b + (s,))
            if ra and rb:
                out.append((fnum(ra[field]), fnum(rb[field])))
        return out


def write_table(path, header, rows):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for row in rows:
            w.writerow(["" if isinstance(x, float) and math.isnan(x) else (f"{x:.4f}" if isinstance(x, float) else x)
                        for x in row])


STAT_COLS = ["mean", "std", "min", "max"]


def stat_header(prefix):
    return [f"{prefix}_{c}" for c in STAT_COLS]


def stat_row(s):
    return [s[c] for c in STAT_COLS]


def comparison(sw, route, ref, cfg):
    """Fuel saving [%] (both models) and travel-time change [s] of cfg relative to ref, per seed."""
    res = {}
    for m, _ in MODELS:
        pairs = sw.paired(route, ref, cfg, f"ego_fuel_{m}_g")
        res[m] = stats([saving_pct(b, x) for b, x in pairs])
    pairs = sw.paired(route, ref, cfg, "ego_travel_time_s")
    res["tt"] = stats([x - b for b, x in pairs])
    res["tt_pct"] = stats([100.0 * (x - b) / b for b, x in pairs if b > 0])
    return res


def label(cfg):
    traffic, ego, rng = cfg
    return f"{ego.upper()} / {traffic}" + ("" if rng == "n/a" else f" / {rng} m")


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    sw = Sweep(sys.argv[1])
    out = os.path.join(sw.dir, "report")
    os.makedirs(out, exist_ok=True)
    md = []
    figs = []

    n_total = len(sw.runs)
    failing = [r for r in sw.runs if r["status"] != "ok"]
    v = sw.meta.get("versions", {})
    md.append(f"# Experiment matrix report: {sw.meta['matrix']['name']}\n")
    md.append("**All numbers in this report are simulated** (SUMO with Wiedemann 99 human drivers and ecovil's "
              "AV / CAV controllers hosted in the simulation); none come from vehicle trials.\n")
    md.append(f"- runs: {n_total} ({n_total - len(failing)} with integrity ok, {len(failing)} failing — listed below)")
    md.append(f"- routes: {', '.join(sw.routes)}; traffic levels: " +
              ", ".join(f"{t['name']} (automated ids {t['automated_ids'] or 'none'})"
                        for t in sw.meta["matrix"]["traffic"]))
    md.append(f"- ego controllers: {', '.join(sw.meta['matrix']['ego_controllers'])}; V2I ranges [m]: "
              f"{', '.join(sw.ranges)}; seeds: {', '.join(str(s) for s in sw.seeds)}")
    md.append("- the V2I range is recorded as n/a where it changes nothing (no connected vehicle: HV or AV ego behind "
              "all-human traffic); such runs ran once per seed")
    md.append(f"- versions: ecovil {v.get('ecovil')} (git {v.get('git_revision')}, {v.get('build_type')}), "
              f"{v.get('sumo')}, Cyclone DDS {v.get('cyclonedds')}, Ipopt {v.get('ipopt')}")
    md.append("- statistics: mean ± std [min, max] over seeds, paired by seed; only runs with integrity ok enter a "
              "comparison (n = seeds used). Fuel saving > 0 means less fuel than the reference; travel-time change "
              "> 0 means slower.\n")
    rtf = [fnum(r["real_time_factor"]) for r in sw.runs]
    rs = stats(rtf)
    if rs["n"]:
        md.append(f"Real-time factor (simulated s / wall s of the stepping loop) per run: median "
                  f"{float(np.median([x for x in rtf if not math.isnan(x)])):.1f}, mean {rs['mean']:.1f}, "
                  f"min {rs['min']:.1f}, max {rs['max']:.1f} over {rs['n']} runs.")
        ww = stats([fnum(r.get("worker_wall_s")) for r in sw.runs])
        if ww["n"]:
            md.append(f"Worker process wall time per run (start-up, network load, run, outputs, plot): mean "
                      f"{ww['mean']:.1f} s, min {ww['min']:.1f} s, max {ww['max']:.1f} s over {ww['n']} runs executed "
                      f"in the last invocation.")
        md.append("")

    # ---- integrity ---------------------------------------------------------------------------
    md.append("## Integrity\n")
    md.append("Every run is checked: zero collisions, zero red-light violations, the ego reaches the window end.\n")
    write_table(os.path.join(out, "integrity_failures.csv"),
                ["run_id", "status", "exit_code", "collisions", "red_violations", "ego_reached_end", "run_dir", "log"],
                [[r["run_id"], r["status"], r["exit_code"], r["collisions"], r["red_violations"],
                  r["ego_reached_end"], r["run_dir"], r["log"]] for r in failing])
    if failing:
        md.append(f"**{len(failing)} of {n_total} runs fail** (table `integrity_failures.csv`):\n")
        md.append("| run | status | exit | collisions | red violations | ego reached end | log |")
        md.append("|---|---|---|---|---|---|---|")
        for r in failing:
            md.append(f"| {r['run_id']} | {r['status']} | {r['exit_code']} | {r['collisions']} | "
                      f"{r['red_violations']} | {r['ego_reached_end']} | {r['log']} |")
        md.append("")
        ts_fail = os.path.join(out, "timespace_failing")
        for r in failing:
            src = os.path.join(r["run_dir"], "timespace.png")
            if os.path.exists(src):
                os.makedirs(ts_fail, exist_ok=True)
                shutil.copyfile(src, os.path.join(ts_fail, r["run_id"] + ".png"))
                md.append(f"Time–space diagram of failing run {r['run_id']}:\n")
                md.append(f"![{r['run_id']}](timespace_failing/{r['run_id']}.png)\n")
    else:
        md.append(f"All {n_total} runs pass.\n")

    base_cfg = (sw.baseline_traffic, "hv", "n/a")

    # ---- savings vs the HV baseline ------------------------------------------------------------
    rows = []
    per_route = {}
    for route in sw.routes:
        per_route[route] = []
        for cfg in sw.configs(route):
            if cfg == base_cfg or sw.baseline_traffic is None:
                continue
            c = comparison(sw, route, base_cfg, cfg)
            per_route[route].append((cfg, c))
            rows.append([route, cfg[0], cfg[1], cfg[2], c["midsuv"]["n"]] + stat_row(c["midsuv"]) +
                        stat_row(c["sumo"]) + stat_row(c["tt"]) + stat_row(c["tt_pct"]))
    write_table(os.path.join(out, "savings_vs_hv_baseline.csv"),
                ["route", "traffic", "ego_controller", "v2i_range_m", "n_seeds"] +
                stat_header("fuel_saving_midsuv_pct") + stat_header("fuel_saving_sumo_pct") +
                stat_header("travel_time_change_s") + stat_header("travel_time_change_pct"), rows)
    md.append("## Ego fuel saving and travel-time change relative to the HV baseline\n")
    md.append(f"Baseline: HV ego behind {sw.baseline_traffic} traffic (same route, same seed). "
              "Table `savings_vs_hv_baseline.csv`; the HV-ego rows behind partial (C)AVs are the "
              "“HV behind partial CAVs vs behind no CAVs” comparison.\n")
    for route in sw.routes:
        md.append(f"### {route}\n")
        md.append("| ego / traffic / range | n | fuel saving MidSUV [%] | fuel saving SUMO [%] | travel-time change [s] |")
        md.append("|---|---|---|---|---|")
        for cfg, c in per_route[route]:
            md.append(f"| {label(cfg)} | {c['midsuv']['n']} | {fmt(c['midsuv'])} | {fmt(c['sumo'])} | {fmt(c['tt'])} |")
        md.append("")
        if per_route[route]:
            fig = plot_savings(out, route, per_route[route])
            figs.append(fig)
            md.append(f"![fuel savings, {route}]({fig})\n")

    # ---- CAV vs AV by range --------------------------------------------------------------------
    rows = []
    md.append("## CAV relative to AV ego (value of the SPaT preview), by V2I range\n")
    md.append("Same route, traffic and seed. Behind all-human traffic the AV ego has no range (n/a); behind partial "
              "(C)AVs the AV ego is compared at the same range (its leaders are then the same CAVs). "
              "Table `cav_vs_av.csv`.\n")
    cav_av = defaultdict(list)
    for route in sw.routes:
        md.append(f"### {route}\n")
        md.append("| traffic | range [m] | n | fuel saving MidSUV [%] | fuel saving SUMO [%] | travel-time change [s] |")
        md.append("|---|---|---|---|---|---|")
        for cfg in sw.configs(route):
            traffic, ego, rng = cfg
            if ego != "cav":
                continue
            av_range = rng if (route, traffic, "av", rng) in {(k[0], k[1], k[2], k[3]) for k in sw.ok} else "n/a"
            ref = (traffic, "av", av_range)
            c = comparison(sw, route, ref, cfg)
            if c["midsuv"]["n"] == 0:
                md.append(f"| {traffic} | {rng} | 0 | no seed with both runs ok (see Integrity) | – | – |")
                continue
            cav_av[(route, traffic)].append((range_key(rng), c))
            rows.append([route, traffic, rng, av_range, c["midsuv"]["n"]] + stat_row(c["midsuv"]) +
                        stat_row(c["sumo"]) + stat_row(c["tt"]))
            md.append(f"| {traffic} | {rng} | {c['midsuv']['n']} | {fmt(c['midsuv'])} | {fmt(c['sumo'])} | "
                      f"{fmt(c['tt'])} |")
        md.append("")
    write_table(os.path.join(out, "cav_vs_av.csv"),
                ["route", "traffic", "v2i_range_m", "av_reference_range_m", "n_seeds"] +
                stat_header("fuel_saving_midsuv_pct") + stat_header("fuel_saving_sumo_pct") +
                stat_header("travel_time_change_s"), rows)
    if cav_av:
        fig = plot_cav_vs_av(out, sw.routes, cav_av)
        figs.append(fig)
        md.append(f"![CAV vs AV]({fig})\n")

    # ---- HV ego behind partial CAVs vs behind none ----------------------------------------------
    rows = []
    md.append("## HV ego behind partial (C)AVs relative to behind no CAVs\n")
    md.append("| route | traffic | range [m] | n | fuel saving MidSUV [%] | fuel saving SUMO [%] | travel-time change [s] |")
    md.append("|---|---|---|---|---|---|---|")
    for route in sw.routes:
        for cfg, c in per_route[route]:
            if cfg[1] != "hv":
                continue
            rows.append([route, cfg[0], cfg[2], c["midsuv"]["n"]] + stat_row(c["midsuv"]) + stat_row(c["sumo"]) +
                        stat_row(c["tt"]))
            md.append(f"| {route} | {cfg[0]} | {cfg[2]} | {c['midsuv']['n']} | {fmt(c['midsuv'])} | "
                      f"{fmt(c['sumo'])} | {fmt(c['tt'])} |")
    md.append("\nTable `hv_behind_partial.csv`. At range 0 the automated vehicles are AVs, above 0 CAVs.\n")
    write_table(os.path.join(out, "hv_behind_partial.csv"),
                ["route", "traffic", "v2i_range_m", "n_seeds"] + stat_header("fuel_saving_midsuv_pct") +
                stat_header("fuel_saving_sumo_pct") + stat_header("travel_time_change_s"), rows)

    # ---- per virtual vehicle: partial vs all-human ---------------------------------------------
    md.append("## Per-vehicle fuel improvement, partial (C)AVs relative to all-human traffic\n")
    md.append("Each vehicle's own window fuel with the HV ego; improvement > 0 means that vehicle used less fuel "
              "behind / as the automated vehicles than in the all-human case (same seed). Table "
              "`per_vehicle_improvement.csv`.\n")
    rows = []
    for route in sw.routes:
        partial = [t for t in sw.traffic if t != sw.baseline_traffic]
        for traffic in partial:
            grid = {m: {} for m, _ in MODELS}
            ids = []
            ranges = sorted({cfg[2] for cfg in sw.configs(route) if cfg[0] == traffic and cfg[1] == "hv"},
                            key=range_key)
            for rng in ranges:
                for s in sw.seeds:
                    a = sw.ok.get((route, sw.baseline_traffic, "hv", "n/a", s))
                    b = sw.ok.get((route, traffic, "hv", rng, s))
                    if not a or not b:
                        continue
                    for vid, vb in sw.veh[b["run_id"]].items():
                        va = sw.veh[a["run_id"]].get(vid)
                        if va is None:
                            continue
                        if vid not in ids:
                            ids.append(vid)
                        for m, _ in MODELS:
                            grid[m].setdefault((vid, rng), []).append(
                                saving_pct(fnum(va[f"fuel_{m}_g"]), fnum(vb[f"fuel_{m}_g"])))
            if not ids:
                continue
            ids.sort(key=lambda x: (x == "ego", int(x) if x.isdigit() else 0))
            kinds = {}
            for vid in ids:
                for rng in ranges:
                    b = sw.ok.get((route, traffic, "hv", rng, sw.seeds[0]))
                    if b and vid in sw.veh[b["run_id"]]:
                        kinds.setdefault(vid, set()).add(sw.veh[b["run_id"]][vid]["kind"])
            for vid in ids:
                for rng in ranges:
                    sm = stats(grid["midsuv"].get((vid, rng), []))
                    ss = stats(grid["sumo"].get((vid, rng), []))
                    rows.append([route, traffic, vid, rng, sm["n"]] + stat_row(sm) + stat_row(ss))
            fig = plot_heatmap(out, route, traffic, ids, ranges, grid, kinds)
            figs.append(fig)
            md.append(f"![per-vehicle improvement, {route}]({fig})\n")
    write_table(os.path.join(out, "per_vehicle_improvement.csv"),
                ["route", "traffic", "vehicle_id", "v2i_range_m", "n_seeds"] + stat_header("improvement_midsuv_pct") +
                stat_header("improvement_sumo_pct"), rows)

    # ---- time-space diagrams of selected runs -------------------------------------------------
    md.append("## Time–space diagrams of selected runs\n")
    ts_dir = os.path.join(out, "timespace")
    os.makedirs(ts_dir, exist_ok=True)
    picked = 0
    for route in sw.routes:
        pref_range = "300" if "300" in sw.ranges else (sw.ranges[len(sw.ranges) // 2] if sw.ranges else "n/a")
        wanted = [base_cfg, (sw.baseline_traffic, "av", "n/a"), (sw.baseline_traffic, "cav", pref_range)]
        wanted += [(t, e, pref_range) for t in sw.traffic if t != sw.baseline_traffic for e in ("hv", "cav")]
        for cfg in wanted:
            for r in sw.runs:
                if (r["route"], r["traffic"], r["ego_controller"], r["v2i_range_m"]) != (route,) + cfg:
                    continue
                src = os.path.join(r["run_dir"], "timespace.png")
                if not os.path.exists(src):
                    continue
                dst = os.path.join(ts_dir, r["run_id"] + ".png")
                shutil.copyfile(src, dst)
                md.append(f"### {r['run_id']} ({r['status']})\n")
                md.append(f"![{r['run_id']}](timespace/{r['run_id']}.png)\n")
                picked += 1
                break
    if picked == 0:
        md.append("No run of the matrix drew a time-space diagram (set plot_seeds in the matrix).\n")

    md.append("## Files\n")
    md.append("Tables: " + ", ".join(f"`{f}`" for f in sorted(os.listdir(out)) if f.endswith(".csv")) + ". "
              "Per-run data: `../runs.csv`, `../vehicles.csv`; resolved matrix and versions: `../sweep.json`.\n")
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print(f"report written to {os.path.join(out, 'report.md')} ({len(figs)} figures, {picked} time-space diagrams)")
    return 0


def plot_savings(out, route, items):
    labels = [label(cfg) for cfg, _ in items]
    x = np.arange(len(items))
    fig, axes = plt.subplots(2, 1, figsize=(max(8, 0.55 * len(items) + 3), 8), sharex=True)
    w = 0.38
    for i, (m, name) in enumerate(MODELS):
        mean = [c[m]["mean"] for _, c in items]
        err = [c[m]["std"] for _, c in items]
        axes[0].bar(x + (i - 0.5) * w, mean, w, yerr=err, capsize=2, label=f"{name} fuel model")
    for i, (_, c) in enumerate(items):
        if c["midsuv"]["n"] == 0:
            axes[0].text(i, 0, "no ok run", rotation=90, ha="center", va="bottom", fontsize=7, color="#d62728")
    axes[0].axhline(0, color="k", lw=0.8)
    axes[0].set_ylabel("ego fuel saving vs HV baseline [%]")
    axes[0].legend()
    axes[0].set_title(f"{route}: ego vs HV ego behind all-human traffic\n(simulated; bars = mean, whiskers = std over seeds)",
                      fontsize=10)
    axes[1].bar(x, [c["tt"]["mean"] for _, c in items], 0.6, yerr=[c["tt"]["std"] for _, c in items], capsize=2,
                color="#7f7f7f")
    axes[1].axhline(0, color="k", lw=0.8)
    axes[1].set_ylabel("ego travel-time change [s]")
    axes[1].set_xticks(x)
    axes[1].set_xticklabels(labels, rotation=60, ha="right", fontsize=8)
    fig.tight_layout()
    name = f"savings_{route}.png"
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)
    return name


def plot_cav_vs_av(out, routes, cav_av):
    fig, axes = plt.subplots(1, len(MODELS), figsize=(12, 4.5), sharey=True)
    for ax, (m, name) in zip(axes, MODELS):
        for (route, traffic), pts in sorted(cav_av.items()):
            pts = sorted(pts, key=lambda p: p[0])
            r = [p[0] for p in pts]
            mean = np.array([p[1][m]["mean"] for p in pts])
            lo = np.array([p[1][m]["min"] for p in pts])
            hi = np.array([p[1][m]["max"] for p in pts])
            line, = ax.plot(r, mean, "o-", label=f"{route}, {traffic}")
            ax.fill_between(r, lo, hi, color=line.get_color(), alpha=0.15)
        ax.axhline(0, color="k", lw=0.8)
        ax.set_xlabel("V2I range [m]")
        ax.set_title(f"{name} fuel model")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("CAV ego fuel saving vs AV ego [%]")
    axes[-1].legend(fontsize=8)
    fig.suptitle("Value of SPaT preview (simulated; mean, band = min..max over seeds)")
    fig.tight_layout()
    name = "cav_vs_av.png"
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)
    return name


def plot_heatmap(out, route, traffic, ids, ranges, grid, kinds):
    fig, axes = plt.subplots(1, len(MODELS), figsize=(4 + 1.3 * len(ranges) * len(MODELS), 0.38 * len(ids) + 2.2))
    vals = [grid[m].get((vid, rng)) for m, _ in MODELS for vid in ids for rng in ranges]
    flat = [x for v in vals if v for x in v if not math.isnan(x)]
    lim = max(1.0, max((abs(x) for x in flat), default=1.0))
    for ax, (m, name) in zip(axes, MODELS):
        a = np.full((len(ids), len(ranges)), np.nan)
        for i, vid in enumerate(ids):
            for j, rng in enumerate(ranges):
                s = stats(grid[m].get((vid, rng), []))
                a[i, j] = s["mean"]
        im = ax.imshow(a, cmap="RdYlGn", vmin=-lim, vmax=lim, aspect="auto")
        for i in range(len(ids)):
            for j in range(len(ranges)):
                if not math.isnan(a[i, j]):
                    ax.text(j, i, f"{a[i, j]:.1f}", ha="center", va="center", fontsize=7)
        ax.set_xticks(range(len(ranges)))
        ax.set_xticklabels([f"{r} m" for r in ranges])
        ax.set_yticks(range(len(ids)))
        ax.set_yticklabels([f"{vid} ({'/'.join(sorted(kinds.get(vid, [])))})" for vid in ids], fontsize=8)
        ax.set_xlabel("V2I range")
        ax.set_title(f"{name} fuel model")
        fig.colorbar(im, ax=ax, label="fuel improvement [%]")
    axes[0].set_ylabel("vehicle (kind in the partial case)")
    fig.suptitle(f"{route}: per-vehicle fuel improvement, {traffic} vs all-human (simulated; mean over seeds)")
    fig.tight_layout()
    name = f"per_vehicle_{route}_{traffic}.png"
    fig.savefig(os.path.join(out, name), dpi=110)
    plt.close(fig)
    return name


if __name__ == "__main__":
    sys.exit(main())
