#!/usr/bin/env python3
"""Report of an experiment-matrix sweep (SCENARIOS.md "Experiment matrix"; `ecovil sweep`).

usage: report.py SWEEP_DIR

Reads SWEEP_DIR/runs.csv, vehicles.csv and sweep.json; writes SWEEP_DIR/report/ with CSV tables,
PNG figures and report.md. Every comparison is given under both fuel models (MidSUV and SUMO's),
as the mean over seeds with its t-based 95 % confidence interval, paired by seed (same seed = same
human drivers); every interval, bar whisker and band in the report is that 95 % t interval (the CSV
tables add std, min and max). A section without data is left out or says in one line why it is
empty.
Baseline: HV ego behind all-human traffic. Runs that fail integrity are listed, never dropped; the
comparisons use only runs whose integrity is ok and say how many seeds went into each number.

Runs are keyed by the sweep's run key (sweep.json `run_key`: route, traffic, ego controller, V2I
range, controller variant, demand_automated share, seed; experiment/sweep.h kRunKeyColumns): a
cell is one value of every key column but the seed, never two variants or shares merged, and a
runs.csv in which two rows share a key is refused. Fuel is reported both as *saving*
(1 - fuel / baseline, ecovil's measure) and as *economy gain* (baseline / fuel - 1 for the same
distance: distance per fuel, the paper's measure; a 30 % saving is a 42.9 % economy gain).
"""
import csv
import json
import math
import os
import shutil
import subprocess
import sys
from collections import defaultdict

import numpy as np
from scipy import stats as sps

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MODELS = [("midsuv", "MidSUV"), ("sumo", "SUMO cross-check")]
# A comparison whose compared vehicle's travel time changed by more than this is flagged: its fuel
# change is partly bought (or paid) with time, never reported silently as a saving.
TT_FLAG_S = 5.0
TT_FLAG_PCT = 3.0
EGO_ORDER = {"hv": 0, "av": 1, "cav": 2, "cav-q": 3, "cav-fuel": 4, "glosa": 5}
# The run key as experiment/sweep.h kRunKeyColumns lists it (sweep.json `run_key`; this default only
# for sweeps written before the key was recorded).
DEFAULT_RUN_KEY = ["route", "traffic", "ego_controller", "v2i_range_m", "controller_variant",
                   "demand_automated_share", "seed"]
# The matrix's lanes axis adds this key column (kRunKeyColumns, before the seed); a Sweep view holds one
# lane count, so the key of DEFAULT_RUN_KEY is unique within it.
LANES_KEY = ["lanes"]
ALL_LANES = "all"


class ReportError(Exception):
    """Input the report cannot be built from without merging or guessing (printed, exit 2)."""


def save_png_svg(fig, out, name):
    """Every report figure as PNG (linked from report.md) and SVG beside it (name ends in .png)."""
    fig.savefig(os.path.join(out, name), dpi=110)
    fig.savefig(os.path.join(out, name[:-4] + ".svg"))
    plt.close(fig)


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
    """n, mean, std, min, max and the t-based 95 % confidence interval of the mean (ci_lo, ci_hi)."""
    v = np.array([x for x in values if not math.isnan(x)], dtype=float)
    if v.size == 0:
        return {"n": 0, "mean": math.nan, "std": math.nan, "min": math.nan, "max": math.nan,
                "ci_lo": math.nan, "ci_hi": math.nan}
    std = float(v.std(ddof=1)) if v.size > 1 else 0.0
    half = float(sps.t.ppf(0.975, v.size - 1) * std / math.sqrt(v.size)) if v.size > 1 else math.nan
    return {"n": int(v.size), "mean": float(v.mean()), "std": std, "min": float(v.min()), "max": float(v.max()),
            "ci_lo": float(v.mean()) - half, "ci_hi": float(v.mean()) + half}


CI_CAPTION = "95 % t interval of the mean over seeds"


def ci_half(s):
    """Half width of the 95 % t interval (0 where there is none: n < 2), for whiskers and bands."""
    return 0.0 if s["n"] < 2 or math.isnan(s["ci_hi"]) else s["ci_hi"] - s["mean"]


def fmt(s, digits=1, unit=""):
    """mean [95 % CI] — the interval is t-based over seeds (n in its own column)."""
    if s["n"] == 0:
        return "–"
    if math.isnan(s["ci_lo"]):
        return f"{s['mean']:.{digits}f}{unit} (n = 1, no interval)"
    return f"{s['mean']:.{digits}f}{unit} [{s['ci_lo']:.{digits}f}, {s['ci_hi']:.{digits}f}]"


def sign_verdict(s):
    """> 0 significantly, < 0 significantly, or not significant (95 % CI spans 0)."""
    if s["n"] < 2 or math.isnan(s["ci_lo"]):
        return "not significant"
    if s["ci_lo"] > 0:
        return "holds"
    if s["ci_hi"] < 0:
        return "does not hold"
    return "not significant"


def tt_flag(c):
    """'⚠ slower' / '⚠ faster' when the travel time changed by > 5 s or > 3 %, else ''."""
    tt, pct = c["tt"]["mean"], c["tt_pct"]["mean"]
    if math.isnan(tt):
        return ""
    if abs(tt) > TT_FLAG_S or (not math.isnan(pct) and abs(pct) > TT_FLAG_PCT):
        return "⚠ slower" if tt > 0 else "⚠ faster"
    return ""


def saving_pct(base, x):
    """Fuel saving [%]: 1 - fuel / baseline (ecovil's measure)."""
    return 100.0 * (base - x) / base if base > 0 else math.nan


def economy_gain_pct(base, x):
    """Fuel economy gain [%]: distance per fuel against the baseline's for the same distance,
    baseline / fuel - 1 (the paper's measure). A 30 % saving is a 42.9 % economy gain."""
    return 100.0 * (base / x - 1.0) if base > 0 and x > 0 else math.nan


def group_label(group):
    """' / th05 / share 0.1' for a (controller variant, demand_automated share) group, '' for none."""
    variant, share = group
    return (f" / {variant}" if variant else "") + (f" / share {share}" if share else "")


class Sweep:
    def __init__(self, d, lanes=None):
        """lanes: with the matrix's lanes axis (runs.csv `lanes`), the view holds the runs of one lane count
        (default the lowest; pairings never mix lane counts); ALL_LANES keeps every run (the run count and
        integrity lists only, never a comparison)."""
        self.dir = d
        runs_csv = os.path.join(d, "runs.csv")
        self.runs = read_csv(runs_csv)
        self.vehicles = read_csv(os.path.join(d, "vehicles.csv"))
        with open(os.path.join(d, "sweep.json")) as f:
            self.meta = json.load(f)
        key_cols = self.meta["matrix"].get("run_key") or DEFAULT_RUN_KEY
        unknown = [c for c in key_cols if c not in DEFAULT_RUN_KEY + LANES_KEY]
        if unknown:
            raise ReportError(f"{os.path.join(d, 'sweep.json')}: run_key: column(s) {', '.join(unknown)} unknown to "
                              "this report.py (it would merge runs that differ in them); update tools/report.py")
        for r in self.runs + self.vehicles:
            for c in ("controller_variant", "demand_automated_share"):
                if r.get(c) is None:
                    r[c] = ""  # a runs.csv written before the column existed
        seen = {}
        for r in self.runs:
            k = tuple(r[c] for c in key_cols)
            if k in seen:
                raise ReportError(f"{runs_csv}: run key: rows {seen[k]} and {r['run_id']} share the key "
                                  + ", ".join(f"{c}={v}" for c, v in zip(key_cols, k))
                                  + " (the report would merge them into one cell)")
            seen[k] = r["run_id"]
        self.lane_counts, self.lanes = select_lanes(self, lanes)
        self.ok = {}  # (route, traffic, ego, range, variant, share, seed) -> run row, integrity ok only
        self.variants_of = defaultdict(list)  # (route, traffic, ego, range, share) -> variants that ran
        self.groups = []  # (variant, share) in runs.csv order
        for r in self.runs:
            k = self.key(r)
            if k[4] not in self.variants_of[k[:4] + (k[5],)]:
                self.variants_of[k[:4] + (k[5],)].append(k[4])
            if k[4:6] not in self.groups:
                self.groups.append(k[4:6])
            if r["status"] == "ok":
                self.ok[k] = r
        self.veh = defaultdict(dict)  # run_id -> vehicle id -> row
        for v in self.vehicles:
            self.veh[v["run_id"]][v["vehicle_id"]] = v
        traffic = self.meta["matrix"]["traffic"]
        self.traffic = [t["name"] for t in traffic]
        baseline = [t["name"] for t in traffic if not t["automated_ids"]]
        self.baseline_traffic = baseline[0] if baseline else None
        self.routes = [r["name"] for r in self.meta["matrix"]["routes"]]
        self.seeds = self.meta["matrix"]["seeds"]
        # The labels the sweep used in run ids and runs.csv (exact; never re-printed with fewer digits).
        self.ranges = self.meta["matrix"].get("v2i_range_labels") or [
            ("%.0f" % x if x == int(x) else repr(float(x))) for x in self.meta["matrix"]["v2i_ranges_m"]]

    @staticmethod
    def key(r):
        return (r["route"], r["traffic"], r["ego_controller"], r["v2i_range_m"], r["controller_variant"],
                r["demand_automated_share"], int(r["seed"]))

    def resolve(self, route, cfg):
        """The configuration that ran for cfg = (traffic, ego, range, variant, share): cfg itself, else the
        same at range n/a (the range changes nothing there), and the variant the sweep ran it under when it
        ran only once (no automated vehicle: variants change nothing); None when nothing ran."""
        traffic, ego, rng, variant, share = cfg
        for r in ([rng, "n/a"] if rng != "n/a" else [rng]):
            vs = self.variants_of.get((route, traffic, ego, r, share))
            if not vs:
                continue
            if variant in vs:
                return (traffic, ego, r, variant, share)
            if len(vs) == 1:
                return (traffic, ego, r, vs[0], share)
        return None

    def get(self, route, cfg, seed):
        """The ok run of cfg (resolved) and seed, or None."""
        c = self.resolve(route, cfg)
        return self.ok.get((route,) + c + (seed,)) if c else None

    def configs(self, route):
        """(traffic, ego, range, variant, share) cells present in runs.csv for a route, in matrix order."""
        seen = []
        for r in self.runs:
            if r["route"] != route:
                continue
            k = self.key(r)[1:6]
            if k not in seen:
                seen.append(k)
        return sorted(seen, key=lambda k: (self.groups.index(k[3:5]), self.traffic.index(k[0]),
                                           EGO_ORDER.get(k[1], 9), range_key(k[2])))

    def groups_of(self, route, traffic, ego):
        """(variant, share) groups with runs of (route, traffic, ego)."""
        return [g for g in self.groups if any(c[0] == traffic and c[1] == ego and c[3:5] == g
                                              for c in self.configs(route))]

    def paired(self, route, a, b, field):
        """Per seed: (a value, b value) where both runs are ok. a/b = (traffic, ego, range, variant, share)."""
        out = []
        for s in self.seeds:
            ra, rb = self.get(route, a, s), self.get(route, b, s)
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


STAT_COLS = ["mean", "std", "min", "max", "ci_lo", "ci_hi"]


def stat_header(prefix):
    return [f"{prefix}_{c}" for c in STAT_COLS]


def stat_row(s):
    return [s[c] for c in STAT_COLS]


def comparison(sw, route, ref, cfg):
    """Fuel saving [%] and fuel economy gain [%] (`<model>_economy`), both models, and travel-time change [s]
    of cfg relative to ref, per seed."""
    res = {}
    for m, _ in MODELS:
        pairs = sw.paired(route, ref, cfg, f"ego_fuel_{m}_g")
        res[m] = stats([saving_pct(b, x) for b, x in pairs])
        res[f"{m}_economy"] = stats([economy_gain_pct(b, x) for b, x in pairs])
    pairs = sw.paired(route, ref, cfg, "ego_travel_time_s")
    res["tt"] = stats([x - b for b, x in pairs])
    res["tt_pct"] = stats([100.0 * (x - b) / b for b, x in pairs if b > 0])
    return res


def label(cfg):
    traffic, ego, rng = cfg[:3]
    return f"{ego.upper()} / {traffic}" + ("" if rng == "n/a" else f" / {rng} m") + group_label(tuple(cfg[3:5]))


def section_header(sw, md):
    """Title, matrix, versions, statistics conventions, calibration and run speed."""
    n_total = len(sw.runs)
    failing = failing_runs(sw)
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
    md.append("- uncertainty: every interval, bar whisker and band in this report (tables and figures) is the t-based "
              "95 % confidence interval of the mean over seeds; a cell with n = 1 has none and says so")
    md.append("- statistics: mean [t-based 95 % confidence interval] over seeds, paired by seed (a seed is a set of "
              "human drivers with their own desired speeds and W99 headways); only runs with integrity ok enter a "
              "comparison (n = seeds used). Fuel saving > 0 means less fuel than the reference; travel-time change "
              f"> 0 means slower. **⚠** marks a comparison whose travel time changed by more than {TT_FLAG_S:g} s or "
              f"{TT_FLAG_PCT:g} %: its fuel change is partly bought with time and is not a like-for-like saving.")
    md.append("- fuel measures: **fuel saving** = 1 − fuel / baseline fuel (ecovil's measure) and **fuel economy "
              "gain** = baseline fuel / fuel − 1 (distance per fuel for the same distance; the paper's measure: "
              "a 30 % saving is a 42.9 % economy gain, and the economy gain can exceed 100 %)")
    md.append("- cells: one per run key (route, traffic, ego, range, controller variant, demand_automated share); "
              "variants and shares are never merged")
    th = sorted({r.get("av_time_headway_s", "") for r in sw.runs if r.get("av_time_headway_s", "")})
    tunings = sorted({r.get("cav_tuning", "") for r in sw.runs if r.get("cav_tuning", "")})
    md.append(f"- **AV/CAV calibration**: AV MPC time headway TH = {', '.join(th) or 'unknown'} s (the original cost "
              "has TH = 0; TH changes the AV's savings a lot, CONTROLLERS.md); CAV planner tuning: "
              f"{', '.join(tunings) or 'unknown'} (auto = chosen per vehicle and replan from the traffic it perceives, "
              "PLANNER.md E4)")
    shares = sw.meta["matrix"].get("demand_automated_share_labels") or []
    if shares:
        md.append("- demand_automated shares (matrix axis, imported corridors: the share of the network's own demand "
                  f"hosted as automated vehicles): {', '.join(shares)} — run ids and labels carry the share")
    variants = sw.meta["matrix"].get("controller_variants", [])
    if variants:
        md.append("- controller variants (matrix axis): " + "; ".join(
            f"{v['name']}: {', '.join(v['overrides'])}" for v in variants) + " — run ids and labels carry the variant")
    md.append("")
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



def failing_runs(sw):
    return [r for r in sw.runs if r["status"] != "ok"]


def section_integrity(sw, md, out):
    """Runs that fail integrity (table integrity_failures.csv), with their time-space diagrams."""
    n_total = len(sw.runs)
    failing = failing_runs(sw)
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


def baseline_cfg(sw, group=("", "")):
    """The HV ego behind all-human traffic in a (variant, share) group (resolved to where it ran)."""
    return (sw.baseline_traffic, "hv", "n/a") + tuple(group)


def baseline_for(sw, route, cfg):
    """The HV baseline of cfg: the HV ego behind all-human traffic in cfg's (variant, share) group, at range
    n/a where it ran once, else at cfg's range (a hosted connected share makes the range matter for it too)."""
    base = baseline_cfg(sw, cfg[3:5])
    if sw.resolve(route, base) is None and cfg[2] != "n/a":
        base = (sw.baseline_traffic, "hv", cfg[2]) + tuple(cfg[3:5])
    return base


def same_cell(sw, route, a, b):
    return sw.resolve(route, a) == sw.resolve(route, b)


def section_savings(sw, md, out, figs):
    """Ego saving vs the HV baseline per configuration; returns route -> [(cfg, comparison)]."""
    rows = []
    per_route = {}
    for route in sw.routes:
        per_route[route] = []
        for cfg in sw.configs(route):
            base_cfg = baseline_for(sw, route, cfg)
            if sw.baseline_traffic is None or same_cell(sw, route, cfg, base_cfg):
                continue
            c = comparison(sw, route, base_cfg, cfg)
            per_route[route].append((cfg, c))
            rows.append([route, cfg[0], cfg[1], cfg[2], cfg[3], cfg[4], c["midsuv"]["n"]] + stat_row(c["midsuv"]) +
                        stat_row(c["sumo"]) + stat_row(c["midsuv_economy"]) + stat_row(c["sumo_economy"]) +
                        stat_row(c["tt"]) + stat_row(c["tt_pct"]) + [tt_flag(c)])
    write_table(os.path.join(out, "savings_vs_hv_baseline.csv"),
                ["route", "traffic", "ego_controller", "v2i_range_m", "controller_variant", "demand_automated_share",
                 "n_seeds"] +
                stat_header("fuel_saving_midsuv_pct") + stat_header("fuel_saving_sumo_pct") +
                stat_header("fuel_economy_gain_midsuv_pct") + stat_header("fuel_economy_gain_sumo_pct") +
                stat_header("travel_time_change_s") + stat_header("travel_time_change_pct") + ["travel_time_flag"], rows)
    md.append("## Ego fuel saving and travel-time change relative to the HV baseline\n")
    md.append(f"Baseline: HV ego behind {sw.baseline_traffic} traffic (same route, same seed). "
              "Table `savings_vs_hv_baseline.csv`; the HV-ego rows behind partial (C)AVs are the "
              "“HV behind partial CAVs vs behind no CAVs” comparison.\n")
    for route in sw.routes:
        md.append(f"### {route}\n")
        md.append("| ego / traffic / range | n | fuel saving MidSUV [%] | fuel saving cross-check [%] | "
                  "fuel economy gain MidSUV [%] | travel-time change [s] | flag |")
        md.append("|---|---|---|---|---|---|---|")
        for cfg, c in per_route[route]:
            md.append(f"| {label(cfg)} | {c['midsuv']['n']} | {fmt(c['midsuv'])} | {fmt(c['sumo'])} | "
                      f"{fmt(c['midsuv_economy'])} | {fmt(c['tt'])} | {tt_flag(c)} |")
        md.append("")
        if per_route[route]:
            fig = plot_savings(out, route, per_route[route])
            figs.append(fig)
            md.append(f"![fuel savings, {route}]({fig})\n")
    return per_route


def section_cav_vs_av(sw, md, out, figs):
    """CAV ego relative to AV ego by V2I range; returns (route, traffic) -> [(range, comparison)]."""
    rows = []
    md.append("## CAV relative to AV ego (value of the SPaT preview), by V2I range\n")
    md.append("Same route, traffic and seed. Behind all-human traffic the AV ego has no range (n/a); behind partial "
              "(C)AVs the AV ego is compared at the same range (its leaders are then the same CAVs). "
              "Table `cav_vs_av.csv`.\n")
    cav_av = defaultdict(list)
    for route in sw.routes:
        md.append(f"### {route}\n")
        md.append("| traffic | range [m] | n | fuel saving MidSUV [%] | fuel saving cross-check [%] | "
                  "travel-time change [s] | flag |")
        md.append("|---|---|---|---|---|---|---|")
        for cfg in sw.configs(route):
            traffic, ego, rng = cfg[:3]
            if ego != "cav":
                continue
            ref = (traffic, "av", rng) + cfg[3:5]
            resolved = sw.resolve(route, ref)
            if resolved is None:
                continue  # no AV ego ran in this cell (e.g. a matrix without the av ego): nothing to pair
            av_range = resolved[2]
            c = comparison(sw, route, ref, cfg)
            where = f"{traffic}{group_label(cfg[3:5])}"
            if c["midsuv"]["n"] == 0:
                md.append(f"| {where} | {rng} | 0 | no seed with both runs ok (see Integrity) | – | – |")
                continue
            cav_av[(route, traffic) + cfg[3:5]].append((range_key(rng), c))
            rows.append([route, traffic, rng, av_range, cfg[3], cfg[4], c["midsuv"]["n"]] + stat_row(c["midsuv"]) +
                        stat_row(c["sumo"]) + stat_row(c["tt"]))
            md.append(f"| {where} | {rng} | {c['midsuv']['n']} | {fmt(c['midsuv'])} | {fmt(c['sumo'])} | "
                      f"{fmt(c['tt'])} | {tt_flag(c)} |")
        md.append("")
    write_table(os.path.join(out, "cav_vs_av.csv"),
                ["route", "traffic", "v2i_range_m", "av_reference_range_m", "controller_variant",
                 "demand_automated_share", "n_seeds"] +
                stat_header("fuel_saving_midsuv_pct") + stat_header("fuel_saving_sumo_pct") +
                stat_header("travel_time_change_s"), rows)
    if cav_av:
        fig = plot_cav_vs_av(out, sw.routes, cav_av)
        figs.append(fig)
        md.append(f"![CAV vs AV]({fig})\n")
    return cav_av


def section_hv_behind_partial(sw, md, out, per_route):
    """HV ego behind partial (C)AVs relative to behind none (rows of section_savings)."""
    rows = []
    md.append("## HV ego behind partial (C)AVs relative to behind no CAVs\n")
    md.append("| route | traffic | range [m] | n | fuel saving MidSUV [%] | fuel saving cross-check [%] | "
              "travel-time change [s] | flag |")
    md.append("|---|---|---|---|---|---|---|---|")
    for route in sw.routes:
        for cfg, c in per_route[route]:
            if cfg[1] != "hv":
                continue
            rows.append([route, cfg[0], cfg[2], cfg[3], cfg[4], c["midsuv"]["n"]] + stat_row(c["midsuv"]) +
                        stat_row(c["sumo"]) + stat_row(c["tt"]))
            md.append(f"| {route} | {cfg[0]}{group_label(cfg[3:5])} | {cfg[2]} | {c['midsuv']['n']} | {fmt(c['midsuv'])} | "
                      f"{fmt(c['sumo'])} | {fmt(c['tt'])} | {tt_flag(c)} |")
    md.append("\nTable `hv_behind_partial.csv`. At range 0 the automated vehicles are AVs, above 0 CAVs.\n")
    write_table(os.path.join(out, "hv_behind_partial.csv"),
                ["route", "traffic", "v2i_range_m", "controller_variant", "demand_automated_share", "n_seeds"] +
                stat_header("fuel_saving_midsuv_pct") + stat_header("fuel_saving_sumo_pct") +
                stat_header("travel_time_change_s"), rows)


def section_per_vehicle(sw, md, out, figs):
    """Each virtual vehicle's fuel improvement, partial (C)AVs vs all-human, as heat maps."""
    md.append("## Per-vehicle fuel improvement, partial (C)AVs relative to all-human traffic\n")
    md.append("Each vehicle's own window fuel with the HV ego; improvement > 0 means that vehicle used less fuel "
              "behind / as the automated vehicles than in the all-human case (same seed). Table "
              "`per_vehicle_improvement.csv`.\n")
    rows = []
    for route in sw.routes:
        partial = [t for t in sw.traffic if t != sw.baseline_traffic]
        for traffic, group in [(t, g) for t in partial for g in sw.groups_of(route, t, "hv")]:
            grid = {m: {} for m, _ in MODELS}
            ids = []
            ranges = sorted({cfg[2] for cfg in sw.configs(route) if cfg[0] == traffic and cfg[1] == "hv" and
                             cfg[3:5] == group}, key=range_key)
            for rng in ranges:
                for m, _ in MODELS:
                    for vid, values in vehicle_fuel_changes(sw, route, traffic, rng, m, group).items():
                        grid[m][(vid, rng)] = values
                        if vid not in ids:
                            ids.append(vid)
            if not ids:
                continue
            ids.sort(key=lambda x: (x == "ego", int(x) if x.isdigit() else 0))
            kinds = {}
            for vid in ids:
                for rng in ranges:
                    b = sw.get(route, (traffic, "hv", rng) + group, sw.seeds[0])
                    if b and vid in sw.veh[b["run_id"]]:
                        kinds.setdefault(vid, set()).add(sw.veh[b["run_id"]][vid]["kind"])
            for vid in ids:
                for rng in ranges:
                    sm = stats(grid["midsuv"].get((vid, rng), []))
                    ss = stats(grid["sumo"].get((vid, rng), []))
                    rows.append([route, traffic, vid, rng, group[0], group[1], sm["n"]] + stat_row(sm) + stat_row(ss))
            fig = plot_heatmap(out, route, traffic, ids, ranges, grid, kinds, group)
            figs.append(fig)
            md.append(f"![per-vehicle improvement, {route}]({fig})\n")
    write_table(os.path.join(out, "per_vehicle_improvement.csv"),
                ["route", "traffic", "vehicle_id", "v2i_range_m", "controller_variant", "demand_automated_share",
                 "n_seeds"] + stat_header("improvement_midsuv_pct") + stat_header("improvement_sumo_pct"), rows)


def section_timespace(sw, md, out):
    """Copies the time-space diagrams of selected runs; returns how many."""
    base_cfg = baseline_cfg(sw)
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
    return picked


def penetration_of(sw, route, traffic):
    """Share of the route's virtual vehicles automated in a traffic level: runs.csv `automated_share` (the
    matrix's penetration axis, or automated ids / virtual vehicles), else from sweep.json's ids; NaN when
    unknown."""
    for r in sw.runs:
        if r["route"] == route and r["traffic"] == traffic and r.get("automated_share", ""):
            return fnum(r["automated_share"])
    route_meta = next((r for r in sw.meta["matrix"]["routes"] if r["name"] == route), {})
    n = route_meta.get("scenario", {}).get("traffic", {}).get("virtual_vehicles")
    for t in sw.meta["matrix"]["traffic"]:
        if t["name"] == traffic and n:
            ids = t.get("automated_ids_by_route", {}).get(route, t["automated_ids"])
            return len(ids) / n
    return math.nan


def section_study_table(sw, md, out):
    """The study's table: ego fuel saving (both fuel models) and travel-time change against the HV baseline,
    by V2I range x penetration, one table per route and ego kind, each cell mean [95 % CI] with n."""
    rows = []
    md.append("## The study's table: fuel saving by V2I range × penetration\n")
    md.append("Ego fuel saving relative to the HV ego behind all-human traffic (same route, same seed; "
              f"mean [{CI_CAPTION}], n = seeds paired), under both fuel models, with the ego's travel-time change "
              "beside it. Penetration = share of the virtual vehicles that are automated (AV at range 0, CAV "
              "above; the matrix's traffic levels and its `automated_share` axis). Table `study_table.csv`.\n")
    for route in sw.routes:
        for ego in sorted({c[1] for c in sw.configs(route)}, key=lambda e: EGO_ORDER.get(e, 9)):
            for group in sw.groups:
                cells = []
                for cfg in sw.configs(route):
                    if cfg[1] != ego or cfg[3:5] != group:
                        continue
                    base = baseline_for(sw, route, cfg)
                    if sw.baseline_traffic is None or same_cell(sw, route, cfg, base):
                        continue
                    c = comparison(sw, route, base, cfg)
                    cells.append((penetration_of(sw, route, cfg[0]), range_key(cfg[2]), cfg, c))
                if not cells:
                    continue
                cells.sort(key=lambda x: (math.inf if math.isnan(x[0]) else x[0], x[1]))
                md.append(f"### {route}, {ego.upper()} ego{group_label(group)}\n")
                md.append("| penetration (traffic) | V2I range [m] | n | fuel saving MidSUV [%] | "
                          "fuel saving cross-check [%] | travel-time change [s] | flag |")
                md.append("|---|---|---|---|---|---|---|")
                for pen, _, cfg, c in cells:
                    pen_text = "?" if math.isnan(pen) else f"{100 * pen:.3g} %"
                    md.append(f"| {pen_text} ({cfg[0]}) | {cfg[2]} | {c['midsuv']['n']} | {fmt(c['midsuv'])} | "
                              f"{fmt(c['sumo'])} | {fmt(c['tt'])} | {tt_flag(c)} |")
                    rows.append([route, ego, cfg[0], pen, cfg[2], cfg[3], cfg[4], c["midsuv"]["n"],
                                 c["midsuv"]["mean"], c["midsuv"]["ci_lo"], c["midsuv"]["ci_hi"],
                                 c["sumo"]["mean"], c["sumo"]["ci_lo"], c["sumo"]["ci_hi"],
                                 c["tt"]["mean"], c["tt"]["ci_lo"], c["tt"]["ci_hi"]])
                md.append("")
    write_table(os.path.join(out, "study_table.csv"),
                ["route", "ego_controller", "traffic", "penetration", "v2i_range_m", "controller_variant",
                 "demand_automated_share", "n_seeds", "fuel_saving_midsuv_pct_mean", "fuel_saving_midsuv_pct_ci_lo",
                 "fuel_saving_midsuv_pct_ci_hi", "fuel_saving_sumo_pct_mean", "fuel_saving_sumo_pct_ci_lo",
                 "fuel_saving_sumo_pct_ci_hi", "travel_time_change_s_mean", "travel_time_change_s_ci_lo",
                 "travel_time_change_s_ci_hi"], rows)


def is_table_row(lines, i):
    """A markdown table line that is neither a header (followed by |---) nor the separator."""
    line = lines[i]
    return (line.startswith("|") and not line.startswith("|---") and
            not (i + 1 < len(lines) and lines[i + 1].startswith("|---")))


def prune_empty(lines):
    """Drops tables without a row and subsections (###) left without content."""
    out = []
    i = 0
    while i < len(lines):
        if (lines[i].startswith("|") and i + 1 < len(lines) and lines[i + 1].startswith("|---") and
                not (i + 2 < len(lines) and lines[i + 2].startswith("|"))):
            i += 2
            continue
        out.append(lines[i])
        i += 1
    kept = []
    for j, line in enumerate(out):
        if line.startswith("### "):
            rest = out[j + 1:]
            nxt = next((k for k, x in enumerate(rest) if x.startswith("#")), len(rest))
            if not any(x.strip() for x in rest[:nxt]):
                continue
        kept.append(line)
    return kept


def has_data(lines):
    return any(is_table_row(lines, i) or lines[i].startswith("![") for i in range(len(lines)))


def add_section(md, omitted, why, fn, *args):
    """Runs a section into its own lines; keeps it when it has a table row or a figure, else notes it in
    `omitted` with `why` (one line in the report instead of an empty section). Returns fn's result."""
    sec = []
    res = fn(args[0], sec, *args[1:])
    sec = prune_empty(sec)
    if has_data(sec):
        md.extend(sec)
    elif sec:
        omitted.append(f"{sec[0].lstrip('# ').strip()} ({why})")
    return res


def section_files(md, out):
    md.append("## Files\n")
    md.append("Tables: " + ", ".join(f"`{f}`" for f in sorted(os.listdir(out)) if f.endswith(".csv")) + ". "
              "Per-run data: `../runs.csv`, `../vehicles.csv`; resolved matrix and versions: `../sweep.json`.\n")


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        sw = Sweep(sys.argv[1])  # with a lanes axis: the runs on the lowest lane count
        lanes_views = {n: Sweep(sys.argv[1], n) for n in sw.lane_counts}
        whole = Sweep(sys.argv[1], ALL_LANES) if sw.lane_counts else sw
    except ReportError as e:
        print(f"report.py: {e}", file=sys.stderr)
        return 2
    out = os.path.join(sw.dir, "report")
    os.makedirs(out, exist_ok=True)
    md = []
    figs = []

    omitted = []  # sections without data: one line each, after the header
    section_header(whole, md)
    if sw.lane_counts:
        md.append(f"Lanes (matrix axis): {', '.join(sw.lane_counts)}. The sections below compare the runs on "
                  f"{sw.lanes} lane{'s' if sw.lanes != '1' else ''}; section “Overtaking” sets the lane counts side "
                  "by side, each paired with the all-human run on its own lane count.\n")
    omitted_at = len(md)
    section_integrity(whole, md, out)
    no_partial = "no traffic level with automated vehicles"
    add_section(md, omitted, "no comparison with the HV baseline ran", section_study_table, sw, out)
    per_route = add_section(md, omitted, "no comparison with the HV baseline ran", section_savings, sw, out, figs)
    cav_av = add_section(md, omitted, "needs both an AV and a CAV ego", section_cav_vs_av, sw, out, figs)
    add_section(md, omitted, "no HV ego behind automated traffic", section_hv_behind_partial, sw, out, per_route)
    add_section(md, omitted, no_partial, section_per_vehicle, sw, out, figs)
    add_section(md, omitted, no_partial, section_vehicle_bars, sw, out, figs)
    add_section(md, omitted, no_partial, section_followers, sw, out)
    add_section(md, omitted, "needs the matrix's lanes axis with two lane counts and automated traffic",
                section_overtaking, lanes_views, out)
    network = add_section(md, omitted, "no comparison with the HV baseline ran", section_network, sw, out)
    add_section(md, omitted, "no run on an imported corridor", section_network_imported, sw, out)
    section_fidelity(sw, md, out, per_route, cav_av, network)
    section_fuel_models(md, out)
    add_section(md, omitted, "no glosa ego paired with an HV ego", section_glosa, sw, out, figs)
    add_section(md, omitted, "no cav-q run paired with a cav run", section_cav_q, sw, out)
    add_section(md, omitted, "no cav-fuel run paired with a cav run", section_cav_q, sw, out, "cav-fuel")
    section_fuel_gap(sw, md, out)
    picked = section_timespace(sw, md, out)
    section_files(md, out)
    if omitted:
        md.insert(omitted_at, "Left out, without data in this matrix: " + "; ".join(omitted) + ".\n")
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    print(f"report written to {os.path.join(out, 'report.md')} ({len(figs)} figures, {picked} time-space diagrams)")
    return 0


def vehicle_changes(sw, route, traffic, rng, change, group=("", "")):
    """vehicle id -> per-seed change(all-human vehicle row, `traffic` vehicle row) (HV ego, `traffic` at `rng`
    vs all-human, same seed, same (variant, share) group)."""
    res = defaultdict(list)
    for seed in sw.seeds:
        a = sw.get(route, baseline_for(sw, route, (traffic, "hv", rng) + tuple(group)), seed)
        b = sw.get(route, (traffic, "hv", rng) + tuple(group), seed)
        if not a or not b:
            continue
        for vid, vb in sw.veh[b["run_id"]].items():
            va = sw.veh[a["run_id"]].get(vid)
            if va is not None:
                res[vid].append(change(va, vb))
    return res


def vehicle_tt_changes(sw, route, traffic, rng, group=("", "")):
    """vehicle id -> per-seed travel-time change [s] (HV ego, `traffic` at `rng` vs all-human)."""
    return vehicle_changes(sw, route, traffic, rng,
                           lambda va, vb: fnum(vb["travel_time_s"]) - fnum(va["travel_time_s"]), group)


def id_order(vid):
    return (vid == "ego", int(vid) if vid.isdigit() else 0)


def section_followers(sw, md, out):
    md.append("## Travel-time change of every vehicle behind partial (C)AVs\n")
    md.append("HV ego; each vehicle's own window travel time in the partial case minus the all-human case, same seed "
              "(mean over seeds, [s]). Table `per_vehicle_travel_time.csv`. The automated vehicles themselves are "
              "marked *.\n")
    rows = []
    for route in sw.routes:
        for traffic, group in [(t, g) for t in sw.traffic if t != sw.baseline_traffic
                               for g in sw.groups_of(route, t, "hv")]:
            auto = set()
            for t in sw.meta["matrix"]["traffic"]:
                if t["name"] == traffic:
                    auto = {str(i) for i in t["automated_ids"]}
            ranges = sorted({cfg[2] for cfg in sw.configs(route) if cfg[0] == traffic and cfg[1] == "hv" and
                             cfg[3:5] == group}, key=range_key)
            if not ranges:
                continue
            grid = {rng: vehicle_tt_changes(sw, route, traffic, rng, group) for rng in ranges}
            ids = sorted({vid for g in grid.values() for vid in g}, key=id_order)
            md.append(f"### {route}, {traffic}{group_label(group)}\n")
            md.append("| vehicle | " + " | ".join(f"{r} m" for r in ranges) + " |")
            md.append("|---|" + "---|" * len(ranges))
            for vid in ids:
                cells = []
                for rng in ranges:
                    st = stats(grid[rng].get(vid, []))
                    rows.append([route, traffic, vid, rng, group[0], group[1], st["n"]] + stat_row(st))
                    cells.append("–" if st["n"] == 0 else f"{st['mean']:+.1f}" + (" ⚠" if st["mean"] > 10 else ""))
                md.append(f"| {vid}{'*' if vid in auto else ''} | " + " | ".join(cells) + " |")
            md.append("")
            worst = [(stats(grid[r].get(v, []))["mean"], v, r) for r in ranges if range_key(r) >= 300 for v in ids
                     if v not in auto]
            worst = [w for w in worst if not math.isnan(w[0])]
            if worst:
                w = max(worst)
                md.append(f"Largest follower loss at ranges ≥ 300 m: vehicle {w[1]} at {w[2]} m, {w[0]:+.1f} s "
                          f"({'within' if w[0] <= 10 else 'above'} the +10 s bound).\n")
    write_table(os.path.join(out, "per_vehicle_travel_time.csv"),
                ["route", "traffic", "vehicle_id", "v2i_range_m", "controller_variant", "demand_automated_share",
                 "n_seeds"] + stat_header("travel_time_change_s"), rows)


def vehicle_fuel_changes(sw, route, traffic, rng, model="midsuv", group=("", "")):
    """vehicle id -> per-seed fuel improvement [%] (HV ego, `traffic` at `rng` vs all-human)."""
    key = f"fuel_{model}_g"
    return vehicle_changes(sw, route, traffic, rng, lambda va, vb: saving_pct(fnum(va[key]), fnum(vb[key])), group)


def section_vehicle_bars(sw, md, out, figs):
    """Per-vehicle bars beside the heat maps: fuel improvement and travel-time change per vehicle id."""
    made = False
    for route in sw.routes:
        for traffic, group in [(t, g) for t in sw.traffic if t != sw.baseline_traffic
                               for g in sw.groups_of(route, t, "hv")]:
            ranges = sorted({cfg[2] for cfg in sw.configs(route) if cfg[0] == traffic and cfg[1] == "hv" and
                             cfg[3:5] == group}, key=range_key)
            if not ranges:
                continue
            fuel = {rng: vehicle_fuel_changes(sw, route, traffic, rng, "midsuv", group) for rng in ranges}
            tt = {rng: vehicle_tt_changes(sw, route, traffic, rng, group) for rng in ranges}
            ids = sorted({vid for g in fuel.values() for vid in g}, key=id_order)
            if not ids:
                continue
            auto = set()
            for t in sw.meta["matrix"]["traffic"]:
                if t["name"] == traffic:
                    auto = {str(i) for i in t["automated_ids"]}
            if not made:
                md.append("### Per-vehicle bars\n")
                md.append("The same comparisons as the heat maps, as bars per vehicle id (one bar per V2I range, "
                          "mean over seeds, whisker = 95 % CI over seeds): MidSUV fuel improvement [%] and "
                          "travel-time change [s]; automated vehicles marked *. PNG and SVG side by side.\n")
                made = True
            fig = plot_vehicle_bars(out, route, traffic, ids, ranges, fuel, tt, auto, group)
            figs.append(fig)
            md.append(f"![per-vehicle bars, {route}, {traffic}{group_label(group)}]({fig}) ([SVG]({fig[:-4]}.svg))\n")


def plot_vehicle_bars(out, route, traffic, ids, ranges, fuel, tt, auto, group=("", "")):
    fig, axes = plt.subplots(2, 1, figsize=(max(8.0, 0.75 * len(ids) + 2.5), 7.5), sharex=True)
    x = np.arange(len(ids))
    width = 0.8 / len(ranges)
    colours = plt.cm.viridis(np.linspace(0.1, 0.9, len(ranges)))
    for ax, grid, ylabel in ((axes[0], fuel, "MidSUV fuel improvement [%]"),
                             (axes[1], tt, "travel-time change [s]")):
        for j, rng in enumerate(ranges):
            st = [stats(grid[rng].get(vid, [])) for vid in ids]
            mean = np.array([s["mean"] for s in st])
            half = np.array([s["ci_hi"] - s["mean"] if not math.isnan(s["ci_hi"]) else 0.0 for s in st])
            ax.bar(x - 0.4 + (j + 0.5) * width, mean, width, yerr=half, capsize=2, color=colours[j],
                   error_kw={"lw": 0.8}, label=f"{rng} m")
        ax.axhline(0, color="k", lw=0.8)
        ax.set_ylabel(ylabel)
        ax.grid(axis="y", alpha=0.3)
    axes[0].legend(title="V2I range", fontsize=8, ncol=min(len(ranges), 5))
    axes[0].set_title("improvement > 0: the vehicle used less fuel than in the all-human case", fontsize=9)
    axes[1].set_title("change > 0: the vehicle took longer than in the all-human case", fontsize=9)
    axes[1].set_xticks(x)
    axes[1].set_xticklabels([f"{vid}*" if vid in auto else vid for vid in ids])
    axes[1].set_xlabel("vehicle id (* = automated in the partial case)")
    fig.suptitle(f"{route}: per vehicle, {traffic}{group_label(group)} vs all-human, HV ego (simulated; mean, "
                 f"whiskers = {CI_CAPTION})")
    fig.tight_layout()
    name = f"per_vehicle_bars_{route}_{traffic}{group_suffix(group)}.png"
    save_png_svg(fig, out, name)
    return name


def ego_speed_difference(run_a, run_b):
    """(max |v_b - v_a| [m/s], first time they differ by > 0.1 m/s [s] or None) of the ego, from the two
    runs' trajectories.csv; None when a file is missing."""
    def ego_speeds(run):
        path = os.path.join(run["run_dir"], "trajectories.csv")
        if not os.path.exists(path):
            return None
        v = {}
        with open(path) as f:
            for r in csv.DictReader(f):
                if r["vehicle_id"] == "ego":
                    v[r["time_s"]] = float(r["speed_mps"])
        return v
    a, b = ego_speeds(run_a), ego_speeds(run_b)
    if a is None or b is None:
        return None
    common = sorted(set(a) & set(b), key=float)
    if not common:
        return None
    diffs = [(float(t), abs(b[t] - a[t])) for t in common]
    first = next((t for t, d in diffs if d > 0.1), None)
    return max(d for _, d in diffs), first


def section_glosa(sw, md, out, figs):
    """glosa ego (W99 + SUMO's device.glosa, range = V2I range) vs the HV ego: same traffic, range, seeds."""
    if "glosa" not in sw.meta["matrix"]["ego_controllers"]:
        return
    md.append("## SUMO's green-light advisory (glosa) ego relative to the HV ego\n")
    md.append("The glosa ego is the HV ego's own W99 driver (same seed = same drawn driver) equipped with SUMO's "
              "device.glosa, its range the V2I range (docs/controllers.md): within that range of a red signal it is "
              "meant to slow the vehicle (a speed time line, not below 5 m/s) so that it arrives at the green onset, "
              "and before a green it cannot pass at its own speed to raise the speed factor up to 1.1. Paired by seed "
              "against the HV ego in the same traffic (at the same range where the HV ego has one). Ego speed "
              "difference: max |v_glosa − v_hv| over the run and the first time it exceeds 0.1 m/s, from the runs' "
              "trajectories.csv (under the sweep's compact outputs only the plot seeds' runs write it: the "
              "speed columns count the seeds compared). Table `glosa_vs_hv.csv`.\n")
    md.append("| route | traffic | range [m] | n | fuel saving MidSUV [%] | fuel saving cross-check [%] | "
              "travel-time change [s] | seeds with speed change | max Δv [m/s] | first Δv at [s] |")
    md.append("|---|---|---|---|---|---|---|---|---|---|")
    rows = []
    acting = []
    for route in sw.routes:
        for cfg in sw.configs(route):
            traffic, ego, rng = cfg[:3]
            if ego != "glosa":
                continue
            ref = (traffic, "hv", rng) + cfg[3:5]
            resolved = sw.resolve(route, ref)
            hv_range = resolved[2] if resolved else "n/a"
            c = comparison(sw, route, ref, cfg)
            changed, max_dv, first = 0, [], []
            for s in sw.seeds:
                a, b = sw.get(route, ref, s), sw.get(route, cfg, s)
                if not a or not b:
                    continue
                d = ego_speed_difference(a, b)
                if d is None:
                    continue
                max_dv.append(d[0])
                if d[1] is not None:
                    changed += 1
                    first.append(d[1])
            dv = max(max_dv) if max_dv else math.nan
            t0 = min(first) if first else math.nan
            if changed:
                acting.append((route, traffic + group_label(cfg[3:5]), rng))
            rows.append([route, traffic, rng, hv_range, cfg[3], cfg[4], c["midsuv"]["n"]] + stat_row(c["midsuv"]) +
                        stat_row(c["sumo"]) + stat_row(c["tt"]) + [changed, len(max_dv), f"{dv:.3f}", f"{t0:.1f}"])
            md.append(f"| {route} | {traffic}{group_label(cfg[3:5])} | {rng} | {c['midsuv']['n']} | {fmt(c['midsuv'])} | "
                      f"{fmt(c['sumo'])} | {fmt(c['tt'])} | {changed} of {len(max_dv)} | {dv:.2f} | "
                      f"{'–' if math.isnan(t0) else f'{t0:.1f}'} |")
    write_table(os.path.join(out, "glosa_vs_hv.csv"),
                ["route", "traffic", "v2i_range_m", "hv_reference_range_m", "controller_variant",
                 "demand_automated_share", "n_seeds"] +
                stat_header("fuel_saving_midsuv_pct") + stat_header("fuel_saving_sumo_pct") +
                stat_header("travel_time_change_s") + ["seeds_speed_changed", "seeds_compared", "max_dv_mps",
                                                       "first_dv_s"], rows)
    md.append("")
    if acting:
        md.append("device.glosa changed the ego's speed in: " +
                  ", ".join(f"{r}/{t}/{g} m" for r, t, g in acting) + ".\n")
    else:
        md.append("device.glosa changed the ego's speed in **no** configuration: fuel and travel time are those of "
                  "the HV ego to the last digit. Measured cause: SUMO 1.15's device only evaluates the first signal of a "
                  "vehicle's route — here the start signal, where every vehicle departs standing in the queue (below "
                  "min-speed, nothing to advise) — and never a later one; a driver departing on s1's approach is "
                  "slowed by it as documented (docs/controllers.md, tests/experiment/kinds_sumo_test.cpp). This is "
                  "SUMO bug eclipse-sumo/sumo#15011 (the device searches the next signal with the previous edge's "
                  "best-lanes list when it enters a lane; fixed in SUMO 1.21.0). Where the glosa ego differs from the "
                  "HV ego in the tables above, it is through its leaders (the automated vehicles of the traffic "
                  "level), not the advisory.\n")
def followers_pairs(sw, route, traffic_a, traffic_b, rng, auto_ids, group=("", "")):
    """Per seed (HV ego): (a, b) of the followers' total MidSUV fuel [g] and mean travel time [s]; followers are
    the human vehicles behind the first automated one, the ego included, complete in both runs."""
    first = min(int(i) for i in auto_ids) if auto_ids else 0
    fuel, tt = [], []
    for seed in sw.seeds:
        ra = sw.get(route, (traffic_a, "hv", rng) + tuple(group), seed)
        rb = sw.get(route, (traffic_b, "hv", rng) + tuple(group), seed)
        if not ra or not rb:
            continue
        va, vb = sw.veh[ra["run_id"]], sw.veh[rb["run_id"]]
        ids = [v for v in va if v in vb and v not in auto_ids and (v == "ego" or (v.isdigit() and int(v) > first))
               and va[v].get("window_complete") == "1" and vb[v].get("window_complete") == "1"]
        if not ids:
            continue
        fuel.append((sum(fnum(va[v]["fuel_midsuv_g"]) for v in ids), sum(fnum(vb[v]["fuel_midsuv_g"]) for v in ids)))
        tt.append((float(np.mean([fnum(va[v]["travel_time_s"]) for v in ids])),
                   float(np.mean([fnum(vb[v]["travel_time_s"]) for v in ids]))))
    return fuel, tt


# The CAV variants compared with the paper's cav (section_cav_q): heading, what differs, table name.
CAV_VARIANTS = {
    "cav-q": ("Queue-aware CAV (cav-q)", "cav-q enters each green window one saturation headway after its predicted "
              "queue discharge (control/queue_estimate.h, docs/queue-aware.md) instead of at the onset plus "
              "dt_des/dt_fea.", "cav_q.csv"),
    "cav-fuel": ("Fuel-aware CAV (cav-fuel)", "cav-fuel refines every replan's entering times and speeds for MidSUV "
                 "fuel (planner::SolveFuelTiming, docs/planner-fuel.md) and drives the refined plan "
                 "(docs/controllers.md).", "cav_fuel.csv"),
}


def one(x):
    """x with one decimal, never '-0.0' (the report's prose; tables keep fmt)."""
    t = f"{x:.1f}"
    return "0.0" if t == "-0.0" else t


def counted(n, what):
    """'1 cell', '3 cells'."""
    return f"{n} {what}" + ("" if n == 1 else "s")


def cav_variant_summary(kind, route, ego_cells, followers):
    """The paragraph "Where <kind> helps on <route>:" of section_cav_q, from the stats its tables print.
    ego_cells: (cell label, range, comparison) of the ego table; followers: (level, partner, [(range label, fuel
    saving stats, travel-time change stats, flag)]) per variant traffic level. Range-0 cells with a saving of
    exactly 0 are both the AV (no difference), counted apart; a saving is significant when its 95 % CI lies
    entirely above (or below) 0; a saving is always given with its travel-time change."""
    parts = []
    same = [lab for lab, rng, c in ego_cells if rng == "0" and c["midsuv"]["n"] > 0 and c["midsuv"]["mean"] == 0.0]
    cells = [(lab, c) for lab, rng, c in ego_cells if lab not in same and c["midsuv"]["n"] > 0]
    if cells:
        lab, c = max(cells, key=lambda x: x[1]["midsuv"]["mean"])
        best = (f"the ego saves the most MidSUV fuel at {lab}: {fmt(c['midsuv'])} %, travel-time change "
                f"{fmt(c['tt'])} s" if c["midsuv"]["mean"] > 0 else
                f"the ego saves fuel in no cell: its largest mean MidSUV saving is at {lab}: {fmt(c['midsuv'])} %, "
                f"travel-time change {fmt(c['tt'])} s")
        above = [lb for lb, x in cells if sign_verdict(x["midsuv"]) == "holds"]
        below = [lb for lb, x in cells if sign_verdict(x["midsuv"]) == "does not hold"]
        rest = len(cells) - len(above) - len(below)
        text = (f"{best}. Of {counted(len(ego_cells), 'cell')}, {len(above)} {'saves' if len(above) == 1 else 'save'} "
                f"fuel with a 95 % CI entirely above 0 and {len(below)} {'uses' if len(below) == 1 else 'use'} more "
                f"fuel ({kind} worse) with a CI entirely below 0"
                + (f" ({', '.join(below)})" if below else ""))
        tail = []
        if same:
            tail.append(f"{len(same)} {'shows' if len(same) == 1 else 'show'} no difference (range 0: both are the AV)")
        if rest:
            tail.append(f"{rest} {'has' if rest == 1 else 'have'} a CI that includes 0 (or n = 1)")
        parts.append(text + ("; " + " and ".join(tail) if tail else "") + ".")
    elif same:
        parts.append(f"the ego shows no difference in any of its {counted(len(same), 'cell')} "
                     "(range 0: both are the AV).")
    else:
        parts.append(f"no {kind} ego is paired with a cav ego on this route.")
    for level, partner, rows in followers:
        if not rows:
            parts.append(f"No follower comparison of {level} with {partner} (no HV-ego runs with both).")
            continue
        fs_mean = float(np.mean([fs["mean"] for _, fs, _, _ in rows]))
        tt_mean = float(np.mean([ts["mean"] for _, _, ts, _ in rows]))
        rng, fs, ts, _ = max(rows, key=lambda x: x[1]["mean"])
        amount = f"save {one(fs_mean)} % fuel" if fs_mean >= 0 else f"use {one(-fs_mean)} % more fuel"
        text = (f"The HV followers behind {level} ({kind}) {amount} relative to {partner} (cav) on average over "
                f"{counted(len(rows), 'range')}, with a mean travel-time change of {one(tt_mean)} s; their largest "
                f"saving is at {rng}: {fmt(fs)} %, travel-time change {fmt(ts)} s.")
        slower = [(r, f, t) for r, f, t, flag in rows if flag.startswith("⚠ slower") and f["mean"] > 0]
        if slower or (tt_mean > 0 and fs_mean > 0):
            worst = max(rows, key=lambda x: x[2]["mean"])
            text += (f" The followers' saving comes with a longer travel time: {one(tt_mean)} s on average over the "
                     f"ranges, up to {one(worst[2]['mean'])} s at {worst[0]}"
                     + (f" (flagged ⚠ slower at {', '.join(r for r, _, _ in slower)})" if slower else "") + ".")
        parts.append(text)
    return f"Where {kind} helps on {route}: " + " ".join(parts) + "\n"


def section_cav_q(sw, md, out, kind="cav-q"):
    """cav (the paper's CAV, green onset + fixed margins) vs a CAV variant (cav-q: queue-aware entering times,
    cav-fuel: fuel-aware timing): the ego, and the human followers behind partial CAVs vs partial CAVs of the
    variant (one sentence instead of a table when no HV-ego run pairs them). Paired over seeds, 95 % t intervals;
    each route ends with the paragraph "Where <kind> helps on <route>:" (cav_variant_summary)."""
    title, what, table = CAV_VARIANTS[kind]
    egos = {r["ego_controller"] for r in sw.runs}
    q_levels = [t for t in sw.meta["matrix"]["traffic"] if t.get("controller") == kind]
    if kind not in egos and not q_levels:
        return
    md.append(f"## {title} relative to the paper's CAV\n")
    md.append(f"{what} Paired "
              f"differences over seeds (same route, traffic, range, seed), mean [95 % CI]: fuel saving of {kind} "
              f"relative to cav [%] (> 0: {kind} uses less), travel-time change [s] (> 0: {kind} slower). Table "
              f"`{table}`.\n")
    rows = []
    for route in sw.routes:
        ego_cells = []  # (cell label, range, comparison) for the paragraph
        followers = []  # (level, partner, [(range label, fuel stats, travel-time stats, flag)])
        md.append(f"### {route}: ego\n")
        md.append("| traffic / range | n | fuel saving MidSUV [%] | fuel saving cross-check [%] | travel-time change [s] | flag |")
        md.append("|---|---|---|---|---|---|")
        for traffic, group in [(t, g) for t in sw.traffic for g in sw.groups]:
            for rng in sw.ranges:
                a, b = (traffic, "cav", rng) + group, (traffic, kind, rng) + group
                if not sw.resolve(route, b) or sw.resolve(route, b)[3:5] != group:
                    continue  # no run of the variant in this group
                c = comparison(sw, route, a, b)
                if c["midsuv"]["n"] == 0:
                    continue
                flag = tt_flag(c)
                if flag == "⚠ slower" and c["midsuv"]["mean"] > 0:
                    flag = "⚠ slower (saving bought with time)"
                rows.append([route, "ego", traffic, rng, group[0], group[1], c["midsuv"]["n"]] + stat_row(c["midsuv"]) +
                            stat_row(c["sumo"]) + stat_row(c["tt"]) + [flag])
                md.append(f"| {traffic} / {rng} m{group_label(group)} | {c['midsuv']['n']} | {fmt(c['midsuv'])} | "
                          f"{fmt(c['sumo'])} | "
                          f"{fmt(c['tt'])} | {flag} |")
                ego_cells.append((f"{traffic} / {rng} m{group_label(group)}", rng, c))
        md.append("")
        for lq in q_levels:
            partner = [t for t in sw.meta["matrix"]["traffic"] if t["name"] != lq["name"] and
                       sorted(t["automated_ids"]) == sorted(lq["automated_ids"]) and t.get("controller", "auto") in
                       ("auto", "cav")]
            if not partner:
                continue
            pa = partner[0]["name"]
            auto = {str(i) for i in lq["automated_ids"]}
            found = []
            for rng, group in [(r, g) for r in sw.ranges for g in sw.groups]:
                if rng == "0":
                    continue  # at range 0 both are the AV
                fuel, tt = followers_pairs(sw, route, pa, lq["name"], rng, auto, group)
                if not fuel:
                    continue
                fs = stats([saving_pct(x, y) for x, y in fuel])
                ts = stats([y - x for x, y in tt])
                tp = stats([100.0 * (y - x) / x for x, y in tt if x > 0])
                flag = tt_flag({"tt": ts, "tt_pct": tp})
                if flag == "⚠ slower" and fs["mean"] > 0:
                    flag = "⚠ slower (saving bought with time)"
                rows.append([route, "followers", f"{lq['name']} vs {pa}", rng, group[0], group[1], fs["n"]] +
                            stat_row(fs) + [math.nan] * len(STAT_COLS) + stat_row(ts) + [flag])
                found.append((f"{rng} m{group_label(group)}", fs, ts, flag))
            followers.append((lq["name"], pa, found))
            md.append(f"### {route}: HV followers behind {lq['name']} ({kind}) vs {pa} (cav), HV ego\n")
            if not found:
                md.append(f"No HV-ego runs with both `{lq['name']}` and `{pa}` in this sweep: no follower "
                          "comparison.\n")
                continue
            md.append("Followers: the human vehicles behind the first automated one, the ego included. Fuel: their total "
                      "MidSUV fuel; travel time: their mean window travel time.\n")
            md.append("| range | n | followers' fuel saving [%] | followers' travel-time change [s] | flag |")
            md.append("|---|---|---|---|---|")
            for rng_label, fs, ts, flag in found:
                md.append(f"| {rng_label} | {fs['n']} | {fmt(fs)} | {fmt(ts)} | {flag} |")
            md.append("")
        if ego_cells or any(f for _, _, f in followers):
            md.append(f"### {route}: where {kind} helps\n")
            md.append(cav_variant_summary(kind, route, ego_cells, followers))
    write_table(os.path.join(out, table),
                ["route", "who", "traffic", "v2i_range_m", "controller_variant", "demand_automated_share", "n_seeds"] +
                stat_header("fuel_saving_midsuv_pct") +
                stat_header("fuel_saving_sumo_pct") + stat_header("travel_time_change_s") + ["travel_time_flag"], rows)


def section_fuel_gap(sw, md, out):
    """The fuel gap of the acceleration-optimal plan to the fuel optimum (`ecovil reference --fuel --out DIR`),
    when fuel_gap.json is in the sweep directory."""
    path = os.path.join(sw.dir, "fuel_gap.json")
    if not os.path.exists(path):
        return
    with open(path) as f:
        g = json.load(f)
    md.append("## Fuel gap: acceleration-optimal plan vs the fuel optimum\n")
    md.append(f"From `{os.path.basename(path)}` (`{g.get('command', 'ecovil reference --fuel')}`, revision "
              f"{g.get('git_revision', '?')}). Both trajectories priced with the exact MidSUV model; the fuel optimum is "
              "an Ipopt transcription through the same windows and final time (src/reference/fuel_reference.h).\n")
    md.append("| case | N | T [s] | plan [g] | fuel optimum [g] | gap [%] | cav-fuel gap [%] |")
    md.append("|---|---|---|---|---|---|---|")

    def cav_fuel(c):  # the cav-fuel plan's gap (tables written before issue 22 have none)
        return f"{c['cav_fuel_gap_pct']:+.2f}" if "cav_fuel_gap_pct" in c else "–"

    for c in g.get("planner_only", []):
        md.append(f"| {c['case']} | {c['num_signals']} | {c['horizon_s']:.1f} | {c['plan_fuel_g']:.2f} | "
                  f"{c['optimum_fuel_g']:.2f} | {c['gap_pct']:+.2f} | {cav_fuel(c)} |" if c.get("ok") else
                  f"| {c['case']} | {c['num_signals']} | – | – | – | no optimum ({c.get('problem', '')}) | |")
    for r in g.get("routes", []):
        ok = [x for x in r.get("replans", []) if x.get("ok")]
        gaps = [x["gap_pct"] for x in ok]
        cf = [x["cav_fuel_gap_pct"] for x in ok if "cav_fuel_gap_pct" in x]
        failed = [x for x in r.get("replans", []) if not x.get("ok")]
        kind = r.get("kind", "cav")
        if gaps:
            md.append(f"| {r['route']} {kind} replans ({len(gaps)} of {len(r['replans'])}) | | | | | mean "
                      f"{np.mean(gaps):+.2f}, median {np.median(gaps):+.2f}, {min(gaps):.2f}…{max(gaps):.2f} | " +
                      (f"mean {np.mean(cf):+.2f}, median {np.median(cf):+.2f}, {min(cf):.2f}…{max(cf):.2f} |"
                       if cf else "– |"))
        for x in failed:
            md.append(f"| {r['route']} {kind} replan t = {x['t_s']:.0f} s | {x.get('num_signals', '')} | | | | "
                      f"no optimum ({x.get('problem', '')}) | |")
    md.append("")


def window_length_km(sw, route):
    for r in sw.meta["matrix"]["routes"]:
        if r["name"] == route:
            if "window_length_m" in r:  # written by the sweep for either kind of corridor
                return r["window_length_m"] / 1000.0
            sc = r["scenario"]
            start = sc["start_signal"]["position_m"]
            return 0.99 * (sc["road"]["stop_sign_m"] - start) / 1000.0
    return math.nan


def section_network(sw, md, out):
    """Fuel per vehicle and per km of the whole string (virtual vehicles and ego), vs the HV baseline."""
    md.append("## Network-wide effect: the whole string\n")
    md.append("Mean fuel per vehicle over the 13 virtual vehicles and the ego, each over its own measurement window, "
              "and the same per km (window length × vehicles); saving relative to the HV baseline run of the same "
              "seed, with the mean travel-time change of all vehicles. Table `network_wide.csv`.\n")
    rows, result = [], {}
    md.append("| route | ego / traffic / range | n | fuel per vehicle MidSUV [g] | per km [g/km] | saving MidSUV [%] | "
              "saving cross-check [%] | mean travel-time change [s] | flag |")
    md.append("|---|---|---|---|---|---|---|---|---|")
    for route in sw.routes:
        km = window_length_km(sw, route)

        def per_vehicle(run, field):
            vals = [fnum(v[field]) for v in sw.veh[run["run_id"]].values()]
            vals = [x for x in vals if not math.isnan(x)]
            return sum(vals) / len(vals) if vals else math.nan

        for cfg in sw.configs(route):
            base_cfg = baseline_for(sw, route, cfg)
            if same_cell(sw, route, cfg, base_cfg):
                continue
            sav = {m: [] for m, _ in MODELS}
            tt, fuel = [], []
            for seed in sw.seeds:
                a = sw.get(route, base_cfg, seed)
                b = sw.get(route, cfg, seed)
                if not a or not b:
                    continue
                for m, _ in MODELS:
                    sav[m].append(saving_pct(per_vehicle(a, f"fuel_{m}_g"), per_vehicle(b, f"fuel_{m}_g")))
                tt.append(per_vehicle(b, "travel_time_s") - per_vehicle(a, "travel_time_s"))
                fuel.append(per_vehicle(b, "fuel_midsuv_g"))
            c = {m: stats(sav[m]) for m, _ in MODELS}
            c["tt"] = stats(tt)
            c["tt_pct"] = {"mean": math.nan}
            f = stats(fuel)
            result[(route, cfg)] = c
            rows.append([route, cfg[0], cfg[1], cfg[2], cfg[3], cfg[4], c["midsuv"]["n"], f["mean"], f["mean"] / km] +
                        stat_row(c["midsuv"]) + stat_row(c["sumo"]) + stat_row(c["tt"]))
            md.append(f"| {route} | {label(cfg)} | {c['midsuv']['n']} | {f['mean']:.1f} | {f['mean'] / km:.1f} | "
                      f"{fmt(c['midsuv'])} | {fmt(c['sumo'])} | {fmt(c['tt'])} | {tt_flag(c)} |")
    md.append("")
    write_table(os.path.join(out, "network_wide.csv"),
                ["route", "traffic", "ego_controller", "v2i_range_m", "controller_variant", "demand_automated_share",
                 "n_seeds", "fuel_per_vehicle_midsuv_g",
                 "fuel_per_vehicle_km_midsuv_gpkm"] + stat_header("saving_midsuv_pct") + stat_header("saving_sumo_pct") +
                stat_header("mean_travel_time_change_s"), rows)
    return result


NETWORK_FIELDS = [("network_fuel_sumo_g_per_vehicle", "fuel per vehicle [g]"),
                  ("network_fuel_sumo_g_per_km", "fuel per km [g/km]"),
                  ("network_travel_time_s_per_vehicle", "mean travel time [s]")]


def section_network_imported(sw, md, out):
    """Imported corridors: the network's own demand (summary.json `network`, runs.csv network_* columns, SUMO's
    fuel model over every demand vehicle's trip). Per demand_automated share > 0: fuel per vehicle and per km and
    mean travel time against the same demand at share 0 (same route, traffic, ego, range, variant), paired over
    seeds with 95 % CIs. Omitted when no run has network columns (generated corridors)."""
    imported = [r for r in sw.runs if r.get("network_fuel_sumo_g_per_vehicle", "")]
    if not imported:
        return
    md.append("## Network-wide (imported corridors)\n")
    md.append("The network's own demand (every demand vehicle's trip, SUMO's fuel model `sumo_emission_class`, the "
              "string excluded), per run: fuel per vehicle, fuel per km and mean travel time. Where the matrix varies "
              "`demand_automated_share` (the share of the demand hosted as automated vehicles), each share > 0 is "
              "compared with the **same demand at share 0** (same route, traffic, ego, range, variant and seed), "
              "paired over seeds: change of each quantity, mean [95 % CI]; fuel change < 0 means less fuel. "
              "Table `network_imported.csv`.\n")
    rows = []
    md.append("| route | ego / traffic / range | share | n | fuel per vehicle [g] | Δ fuel per vehicle [%] | "
              "fuel per km [g/km] | Δ fuel per km [%] | mean travel time [s] | Δ travel time [s] |")
    md.append("|---|---|---|---|---|---|---|---|---|---|")
    for route in sw.routes:
        for cfg in sw.configs(route):
            share = cfg[4]
            runs = [sw.get(route, cfg, seed) for seed in sw.seeds]
            runs = [r for r in runs if r and r.get("network_fuel_sumo_g_per_vehicle", "")]
            if not runs:
                continue
            absolute = {f: stats([fnum(r[f]) for r in runs]) for f, _ in NETWORK_FIELDS}
            change = {f: stats([]) for f, _ in NETWORK_FIELDS}
            base = None
            if share and fnum(share) > 0:
                base = cfg[:4] + ("0",)
                for f, _ in NETWORK_FIELDS:
                    pairs = sw.paired(route, base, cfg, f)
                    if f.endswith("travel_time_s_per_vehicle"):
                        change[f] = stats([x - b for b, x in pairs])
                    else:
                        change[f] = stats([100.0 * (x - b) / b if b > 0 else math.nan for b, x in pairs])
            n = change[NETWORK_FIELDS[0][0]]["n"] if base else absolute[NETWORK_FIELDS[0][0]]["n"]
            rows.append([route, cfg[0], cfg[1], cfg[2], cfg[3], share, n] +
                        [x for f, _ in NETWORK_FIELDS for x in (absolute[f]["mean"],) + tuple(stat_row(change[f]))])
            cells = []
            for f, _ in NETWORK_FIELDS:
                cells.append(f"{absolute[f]['mean']:.2f}")
                cells.append(fmt(change[f], 2) if base else "reference" if share and fnum(share) == 0 else "–")
            md.append(f"| {route} | {label(cfg[:4] + ('',))} | {share or 'scenario'} | {n} | " + " | ".join(cells) + " |")
    md.append("")
    header = ["route", "traffic", "ego_controller", "v2i_range_m", "controller_variant", "demand_automated_share",
              "n_seeds"]
    for f, _ in NETWORK_FIELDS:
        short = f[len("network_"):]
        header += [f"{short}_mean"] + stat_header(f"{short}_change_vs_share0" +
                                                  ("_s" if short.endswith("_s_per_vehicle") else "_pct"))
    write_table(os.path.join(out, "network_imported.csv"), header, rows)


def section_fidelity(sw, md, out, per_route, cav_av, network):
    """One verdict per qualitative finding of the study (holds / does not hold / not significant)."""
    md.append("## Fidelity: the study's findings, simulated\n")
    md.append("**Which fuel measure the paper uses:** the paper reports *fuel economy improvement* (distance per "
              "fuel, baseline fuel / fuel − 1 for the same distance; its per-vehicle figure goes above 100 %), while "
              "the fuel columns of this report are *fuel savings* (1 − fuel / baseline fuel). The two differ by that "
              "conversion (a 30 % saving is a 42.9 % economy gain), so compare the paper's percentages with the "
              "**economy gain** column below, not with the saving.\n")
    md.append("Each finding with the simulated effect (mean [95 % CI] over seeds, both fuel models) and a plain "
              "verdict: *holds* (interval above 0 under both models, travel time within 5 s), *does not hold* "
              "(interval below 0 under a model), *not significant* (an interval spans 0), or *holds, bought with "
              "time* (significant saving but the travel time changed by more than the flag threshold).\n")
    md.append("| finding | route | comparison | saving MidSUV [%] | saving cross-check [%] | economy gain MidSUV [%] | "
              "economy gain cross-check [%] | travel time [s] | verdict |")
    md.append("|---|---|---|---|---|---|---|---|---|")
    findings = []

    def verdict(c):
        vs = [sign_verdict(c[m]) for m, _ in MODELS]
        if "does not hold" in vs:
            v = "does not hold"
        elif all(x == "holds" for x in vs):
            v = "holds, bought with time" if tt_flag(c) else "holds"
        else:
            v = "not significant"
        return v

    def add(finding, route, what, c):
        v = verdict(c)
        econ = {m: c.get(f"{m}_economy", {"n": 0}) for m, _ in MODELS}
        findings.append({"finding": finding, "route": route, "comparison": what, "verdict": v,
                         "fuel_saving_midsuv_pct": c["midsuv"].get("mean"),
                         "fuel_economy_gain_midsuv_pct": econ["midsuv"].get("mean")})
        md.append(f"| {finding} | {route} | {what} | {fmt(c['midsuv'])} | {fmt(c['sumo'])} | {fmt(econ['midsuv'])} | "
                  f"{fmt(econ['sumo'])} | {fmt(c['tt'])} | {v} |")

    for route in sw.routes:
        for cfg, c in per_route[route]:
            if cfg[:3] == (sw.baseline_traffic, "av", "n/a"):
                add("automation alone saves fuel", route, f"AV ego vs HV ego, no CAVs{group_label(cfg[3:5])}", c)
        for (r, traffic, *group), pts in sorted(cav_av.items()):
            if r != route:
                continue
            for rk, c in sorted(pts, key=lambda p: p[0]):
                if rk > 0:
                    add("preview adds to it", route, f"CAV vs AV ego, {traffic}, {rk:g} m{group_label(tuple(group))}",
                        c)
        # savings grow with range: per-seed slope of the CAV ego saving (vs HV baseline) over range > 0
        for traffic, group in [(t, g) for t in sw.traffic for g in sw.groups]:
            pts = {m: [] for m, _ in MODELS}
            for cfg, c in per_route[route]:
                if (cfg[0] == traffic and cfg[1] == "cav" and cfg[3:5] == group and cfg[2] != "n/a"
                        and float(cfg[2]) > 0):
                    for m, _ in MODELS:
                        for b, x in sw.paired(route, baseline_for(sw, route, cfg), cfg, f"ego_fuel_{m}_g"):
                            pts[m].append((float(cfg[2]), saving_pct(b, x)))
            if len({p[0] for p in pts["midsuv"]}) < 3:
                continue
            cells, vs = [], []
            for m, _ in MODELS:
                xs, ys = zip(*pts[m])
                reg = sps.linregress(xs, ys)
                half = sps.t.ppf(0.975, len(xs) - 2) * reg.stderr
                cells.append(f"{1000 * reg.slope:+.2f} [{1000 * (reg.slope - half):+.2f}, {1000 * (reg.slope + half):+.2f}] %/km")
                vs.append("holds" if reg.slope - half > 0 else ("does not hold" if reg.slope + half < 0 else
                                                               "not significant"))
            v = "does not hold" if "does not hold" in vs else ("holds" if all(x == "holds" for x in vs) else
                                                             "not significant")
            findings.append({"finding": "savings grow with V2I range", "route": route,
                             "comparison": traffic + group_label(group), "verdict": v})
            md.append(f"| savings grow with V2I range | {route} | CAV ego saving vs range (slope), "
                      f"{traffic}{group_label(group)} | {cells[0]} | {cells[1]} | – | – | – | {v} |")
        for cfg, c in per_route[route]:
            if cfg[1] == "hv" and cfg[0] != sw.baseline_traffic and cfg[2] != "n/a" and float(cfg[2]) > 0:
                add("humans behind a few CAVs save fuel", route,
                    f"HV ego behind {cfg[0]} CAVs, {cfg[2]} m{group_label(cfg[3:5])}", c)
        for cfg, c in per_route[route]:
            if cfg[1] == "cav" and cfg[2] != "n/a" and float(cfg[2]) >= 150:
                tt = c["tt"]
                ok = tt["n"] > 0 and abs(tt["mean"]) <= TT_FLAG_S
                v = "holds" if ok else "does not hold"
                findings.append({"finding": "travel time stays close to the human baseline", "route": route,
                                 "comparison": label(cfg), "verdict": v})
                md.append(f"| travel time stays close to the human baseline (±{TT_FLAG_S:g} s) | {route} | "
                          f"CAV ego {cfg[0]}, {cfg[2]} m{group_label(cfg[3:5])} | – | – | – | – | {fmt(tt)} | {v} |")
    md.append("")
    counts = defaultdict(lambda: defaultdict(int))
    for f in findings:
        counts[f["finding"]][f["verdict"]] += 1
    md.append("Summary: " + "; ".join(f"**{k}**: " + ", ".join(f"{n} {v}" for v, n in sorted(d.items()))
                                      for k, d in counts.items()) + ".\n")
    with open(os.path.join(out, "fidelity.json"), "w") as f:
        json.dump(findings, f, indent=2)


def select_lanes(sw, lanes):
    """The lanes view of a Sweep: (lane counts of the matrix's lanes axis as runs.csv spells them, lowest first;
    the count this view holds, or None without the axis or for ALL_LANES). Keeps in sw.runs / sw.vehicles only
    the runs of that count."""
    counts = sorted({r.get("lanes", "") for r in sw.runs if r.get("lanes", "")}, key=int)
    if not counts or lanes == ALL_LANES:
        return counts, None
    want = counts[0] if lanes is None else str(lanes)
    if want not in counts:
        raise ReportError(f"{os.path.join(sw.dir, 'runs.csv')}: no run on {want} lanes (the sweep ran "
                          f"{', '.join(counts)})")
    sw.runs = [r for r in sw.runs if r.get("lanes", "") == want]
    ids = {r["run_id"] for r in sw.runs}
    sw.vehicles = [v for v in sw.vehicles if v["run_id"] in ids]
    return counts, want


def automated_ids_of(sw, route, traffic):
    """The automated vehicle ids (strings) of a traffic level on a route (a penetration level's are per route)."""
    for t in sw.meta["matrix"]["traffic"]:
        if t["name"] == traffic:
            return {str(i) for i in t.get("automated_ids_by_route", {}).get(route, t["automated_ids"])}
    return set()


def overtaken_by(sw, run, vid):
    """How many humans overtook vehicle `vid` in `run` (summary.json per-vehicle `overtaken_by`, via vehicles.csv
    where it has the column); None when the run did not record it."""
    v = sw.veh[run["run_id"]].get(vid, {})
    if v.get("overtaken_by", "") != "":
        return fnum(v["overtaken_by"])
    try:
        with open(os.path.join(run["run_dir"], "summary.json")) as f:
            summary = json.load(f)
    except (OSError, ValueError):
        return None
    for e in summary.get("vehicles", []) if isinstance(summary, dict) else []:
        if isinstance(e, dict) and str(e.get("id")) == vid and isinstance(e.get("overtaken_by"), (int, float)):
            return float(e["overtaken_by"])
    return None


def overtaking_row(sw, route, traffic, rng, auto):
    """Followers (followers_pairs: humans behind the first automated vehicle, HV ego included) of `traffic` at
    `rng` against the all-human run on the same lane count and seed: fuel saving [%] (MidSUV, their total) and
    travel-time change [s] and [%] (their mean), the per-seed savings (for the lane-count difference), and per
    automated id the stats of how many humans overtook it (None where a run did not record it)."""
    by_seed = {}
    seeds = sw.seeds
    try:
        for seed in seeds:  # followers_pairs over one seed at a time: its pairs carry no seed
            sw.seeds = [seed]
            fuel, tt = followers_pairs(sw, route, sw.baseline_traffic, traffic, rng, auto)
            if fuel:
                by_seed[seed] = (fuel[0], tt[0])
    finally:
        sw.seeds = seeds
    c = {"fuel": stats([saving_pct(*f) for f, _ in by_seed.values()]),
         "tt": stats([t[1] - t[0] for _, t in by_seed.values()]),
         "tt_pct": stats([100.0 * (t[1] - t[0]) / t[0] for _, t in by_seed.values() if t[0] > 0]),
         "by_seed": {seed: saving_pct(*f) for seed, (f, _) in by_seed.items()}, "overtaken": {}}
    for vid in sorted(auto, key=id_order):
        counts = [overtaken_by(sw, run, vid) for run in
                  (sw.get(route, (traffic, "hv", rng, "", ""), seed) for seed in by_seed) if run]
        c["overtaken"][vid] = None if not counts or any(x is None for x in counts) else stats(counts)
    return c


def overtaking_verdict(c):
    """'humans behind a few CAVs save fuel': sign_verdict of the followers' saving, and when it holds with a travel
    time changed beyond the flag, that it is bought with time."""
    v = sign_verdict(c["fuel"])
    flag = tt_flag(c)
    if v == "holds" and flag == "⚠ slower":
        return "holds, bought with time (⚠ slower)"
    return v


def overtaken_text(c):
    if not c["overtaken"] or any(s is None for s in c["overtaken"].values()):
        return "not recorded"
    return "; ".join(f"{vid}: {fmt(s)}" for vid, s in c["overtaken"].items())


def section_overtaking(views, md, out):
    """Humans behind a few (C)AVs on one lane and on several: the followers' fuel saving and travel-time change
    against the all-human run on the same lane count (same seed), the humans that overtook each automated vehicle,
    and the verdict for "humans behind a few CAVs save fuel" per lane count. `views`: lane count -> Sweep."""
    md.append("## Overtaking: humans behind a few (C)AVs on one lane and on several\n")
    if len(views) < 2:
        return  # needs the matrix's lanes axis with two lane counts
    counts = list(views)
    first = views[counts[0]]
    md.append("On several lanes the humans behind a (seemingly) slow CAV can overtake it and lose the smoothing it "
              "gives the vehicles behind it. HV ego; **followers** = the human vehicles that start behind the first "
              "automated one, the ego included, complete in both runs (as in the cav-q section); their fuel is their "
              "total MidSUV window fuel, their travel time their mean window travel time. Each partial run is paired "
              "with the all-human run **on the same lane count and seed** (lane counts are never mixed in a pairing). "
              f"Fuel saving > 0: the followers used less fuel than behind all-human traffic; mean [{CI_CAPTION}]. "
              "Verdict for “humans behind a few CAVs save fuel”: *holds* (interval above 0), *does not hold* (below "
              "0), *not significant* (spans 0 or n < 2); a saving with the travel time up by more than "
              f"{TT_FLAG_S:g} s or {TT_FLAG_PCT:g} % is marked *bought with time*. Δ saving = the saving on "
              f"{counts[-1]} lanes minus on {counts[0]}, paired by seed. Overtaken by = humans that went from behind "
              "an automated vehicle to ahead of it (summary.json `overtaken_by`), mean [CI] over seeds per automated "
              "id. At range 0 the automated vehicles are AVs. Table `overtaking.csv`.\n")
    rows = []
    verdicts = defaultdict(lambda: defaultdict(int))
    for route in first.routes:
        md.append(f"### {route}\n")
        head = "| traffic (penetration) | range [m] |"
        sep = "|---|---|"
        for n in counts:
            head += (f" n ({n} l) | followers' fuel saving, {n} lane{'s' if n != '1' else ''} [%] | "
                     f"travel-time change, {n} l [s] | verdict, {n} l |")
            sep += "---|---|---|---|"
        head += f" Δ saving {counts[-1]} − {counts[0]} lanes [%] | overtaken by (per automated id, {counts[-1]} l) |"
        sep += "---|---|"
        md.append(head)
        md.append(sep)
        levels = [t for t in first.traffic if t != first.baseline_traffic]
        for traffic in levels:
            auto = automated_ids_of(first, route, traffic)
            if not auto:
                continue
            ranges = sorted({cfg[2] for v in views.values() for cfg in v.configs(route)
                             if cfg[0] == traffic and cfg[1] == "hv"}, key=range_key)
            pen = penetration_of(first, route, traffic)
            pen_text = "?" if math.isnan(pen) else f"{100 * pen:.3g} %"
            for rng in ranges:
                res = {n: overtaking_row(views[n], route, traffic, rng, auto) for n in counts}
                if all(r["fuel"]["n"] == 0 for r in res.values()):
                    continue
                a, b = res[counts[0]]["by_seed"], res[counts[-1]]["by_seed"]
                delta = stats([b[s] - a[s] for s in a if s in b])
                line = f"| {traffic} ({len(auto)} automated: {pen_text}) | {rng} |"
                for n in counts:
                    c = res[n]
                    verdict = overtaking_verdict(c)
                    flag = tt_flag(c)
                    verdicts[n][verdict] += 1
                    line += (f" {c['fuel']['n']} | {fmt(c['fuel'])} | {fmt(c['tt'])}{' ' + flag if flag else ''} | "
                             f"{verdict} |")
                    rows.append([route, traffic, pen, rng, n, c["fuel"]["n"]] + stat_row(c["fuel"]) +
                                stat_row(c["tt"]) + stat_row(c["tt_pct"]) + [flag, verdict] +
                                (stat_row(delta) if n == counts[-1] else [math.nan] * len(STAT_COLS)) +
                                [overtaken_text(c)])
                line += f" {fmt(delta)} | {overtaken_text(res[counts[-1]])} |"
                md.append(line)
        md.append("")
    write_table(os.path.join(out, "overtaking.csv"),
                ["route", "traffic", "penetration", "v2i_range_m", "lanes", "n_seeds"] +
                stat_header("followers_fuel_saving_midsuv_pct") + stat_header("followers_travel_time_change_s") +
                stat_header("followers_travel_time_change_pct") + ["travel_time_flag", "verdict"] +
                stat_header(f"fuel_saving_lanes{counts[-1]}_minus_lanes{counts[0]}_pct") +
                ["overtaken_by_per_automated_id"], rows)
    for n in counts:
        if verdicts[n]:
            md.append(f"“Humans behind a few CAVs save fuel” on {n} lane{'s' if n != '1' else ''}: " +
                      ", ".join(f"{k} in {v}" for k, v in sorted(verdicts[n].items())) + " of "
                      f"{sum(verdicts[n].values())} (route, penetration, range) cells.\n")
    for n in counts:
        failing = failing_runs(views[n])
        md.append(f"Integrity on {n} lane{'s' if n != '1' else ''}: {len(views[n].runs) - len(failing)} of "
                  f"{len(views[n].runs)} runs ok" + (f" (failing: {', '.join(r['run_id'] for r in failing)})"
                                                     if failing else "") + ".\n")


def section_fuel_models(md, out):
    md.append("## Fuel models: why this cross-check\n")
    md.append("Spot values of SUMO's candidate emission classes against the primary MidSUV model and one standard "
              "drive cycle, computed with SUMO's `emissionsDrivingCycle` (`tools/fuel_crosscheck.py`):\n")
    try:
        sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
        import fuel_crosscheck  # noqa: E402
        res = fuel_crosscheck.evaluate()
        with open(os.path.join(out, "fuel_crosscheck.json"), "w") as f:
            json.dump(res, f, indent=2)
        md.append(fuel_crosscheck.markdown(res))
    except (OSError, subprocess.CalledProcessError) as e:
        md.append(f"(not computed: {e})\n")



def plot_savings(out, route, items):
    labels = [label(cfg) for cfg, _ in items]
    x = np.arange(len(items))
    fig, axes = plt.subplots(2, 1, figsize=(max(8, 0.55 * len(items) + 3), 8), sharex=True)
    w = 0.38
    for i, (m, name) in enumerate(MODELS):
        mean = [c[m]["mean"] for _, c in items]
        err = [ci_half(c[m]) for _, c in items]  # 0 without an interval (all-NaN breaks errorbar)
        axes[0].bar(x + (i - 0.5) * w, mean, w, yerr=err, capsize=2, label=f"{name} fuel model")
    for i, (_, c) in enumerate(items):
        if c["midsuv"]["n"] == 0:
            axes[0].text(i, 0, "no ok run", rotation=90, ha="center", va="bottom", fontsize=7, color="#d62728")
    axes[0].axhline(0, color="k", lw=0.8)
    axes[0].set_ylabel("ego fuel saving vs HV baseline [%]")
    axes[0].legend()
    axes[0].set_title(f"{route}: ego vs HV ego behind all-human traffic\n(simulated; bars = mean, whiskers = {CI_CAPTION})",
                      fontsize=10)
    axes[1].bar(x, [c["tt"]["mean"] for _, c in items], 0.6,
                yerr=[ci_half(c["tt"]) for _, c in items], capsize=2,
                color="#7f7f7f")
    axes[1].axhline(0, color="k", lw=0.8)
    axes[1].set_ylabel("ego travel-time change [s]")
    axes[1].set_xticks(x)
    axes[1].set_xticklabels(labels, rotation=60, ha="right", fontsize=8)
    fig.tight_layout()
    name = f"savings_{route}.png"
    save_png_svg(fig, out, name)
    return name


def plot_cav_vs_av(out, routes, cav_av):
    fig, axes = plt.subplots(1, len(MODELS), figsize=(12, 4.5), sharey=True)
    for ax, (m, name) in zip(axes, MODELS):
        for (route, traffic, *group), pts in sorted(cav_av.items()):
            pts = sorted(pts, key=lambda p: p[0])
            r = [p[0] for p in pts]
            mean = np.array([p[1][m]["mean"] for p in pts])
            lo = mean - np.array([ci_half(p[1][m]) for p in pts])
            hi = mean + np.array([ci_half(p[1][m]) for p in pts])
            line, = ax.plot(r, mean, "o-", label=f"{route}, {traffic}{group_label(tuple(group))}")
            ax.fill_between(r, lo, hi, color=line.get_color(), alpha=0.15)
        ax.axhline(0, color="k", lw=0.8)
        ax.set_xlabel("V2I range [m]")
        ax.set_title(f"{name} fuel model")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("CAV ego fuel saving vs AV ego [%]")
    axes[-1].legend(fontsize=8)
    fig.suptitle(f"Value of SPaT preview (simulated; mean, band = {CI_CAPTION})")
    fig.tight_layout()
    name = "cav_vs_av.png"
    save_png_svg(fig, out, name)
    return name


def group_suffix(group):
    """File-name part of a (variant, share) group: '_th05_share0.1', '' for none."""
    return "".join(f"_{x}" for x in (group[0], f"share{group[1]}" if group[1] else "") if x)


def plot_heatmap(out, route, traffic, ids, ranges, grid, kinds, group=("", "")):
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
    fig.suptitle(f"{route}: per-vehicle fuel improvement, {traffic}{group_label(group)} vs all-human "
                 "(simulated; cells = mean over seeds, their 95 % t intervals in per_vehicle_improvement.csv)")
    fig.tight_layout()
    name = f"per_vehicle_{route}_{traffic}{group_suffix(group)}.png"
    save_png_svg(fig, out, name)
    return name


if __name__ == "__main__":
    sys.exit(main())
