"""tools/report.py on a fixture sweep directory: runs.csv / vehicles.csv in the columns the sweep's
table writer (src/experiment/sweep_tables.cpp) writes, and a minimal sweep.json."""
import csv
import json
import math
import os
import subprocess
import sys

import pytest

SOURCE = os.environ.get("ECOVIL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TOOLS = os.path.join(SOURCE, "tools")
sys.path.insert(0, TOOLS)
import report  # noqa: E402

RUN_COLUMNS = ("run_id,route,traffic,automated_ids,ego_controller,v2i_range_m,seed,status,exit_code,"
               "ego_fuel_midsuv_g,ego_fuel_sumo_g,ego_travel_time_s,ego_stops,ego_reached_end,collisions,"
               "red_violations,integrity_ok,simulated_s,wall_s,real_time_factor,worker_wall_s,run_dir,"
               "log,controller_variant,av_time_headway_s,cav_tuning").split(",")
VEHICLE_COLUMNS = ("run_id,route,traffic,ego_controller,v2i_range_m,seed,vehicle_id,kind,window_complete,"
                   "fuel_midsuv_g,fuel_sumo_g,travel_time_s,stops,collisions,red_violations,"
                   "controller_variant").split(",")
SEEDS = [1, 2, 3]

# (traffic, ego, range) -> per seed (ego fuel MidSUV g, ego fuel SUMO g, ego travel time s)
EGO = {
    ("none", "hv", "n/a"): [(100.0, 200.0, 120.0), (110.0, 220.0, 121.0), (90.0, 180.0, 119.0)],
    # AV: 10, 9, 11 % less fuel under both models, same travel time -> a clean saving
    ("none", "av", "n/a"): [(90.0, 180.0, 120.0), (100.1, 200.2, 121.0), (80.1, 160.2, 119.0)],
    # CAV at 300 m: 20 % less fuel, but 20 s slower -> flagged
    ("none", "cav", "300"): [(80.0, 160.0, 140.0), (88.0, 176.0, 141.0), (72.0, 144.0, 139.0)],
    ("partial", "hv", "300"): [(95.0, 190.0, 120.0), (104.5, 209.0, 121.0), (85.5, 171.0, 119.0)],
}


TRAFFIC = [{"name": "none", "automated_ids": []}, {"name": "partial", "automated_ids": [1]}]


def write_fixture(d, failing_seed=None, ego=None, traffic=None, follower=None):
    """The sweep of `ego` ((traffic, ego, range) -> per seed (ego fuel MidSUV g, SUMO g, travel time s); default
    EGO) over the traffic levels `traffic` (sweep.json entries; default TRAFFIC) on route r1. Vehicles 1, 2 and the
    ego in every run; vehicle 2's per-seed (fuel MidSUV g, travel time s) from follower[(traffic, ego, range)],
    else 54 g behind an automated vehicle 1 (10 % less) and 60 g behind a human, 100 s."""
    cells = EGO if ego is None else ego
    traffic_levels = TRAFFIC if traffic is None else traffic
    automated = {t["name"]: [str(i) for i in t["automated_ids"]] for t in traffic_levels}
    os.makedirs(d, exist_ok=True)
    runs, vehicles = [], []
    for (traffic, ego, rng), values in cells.items():
        for i, (seed, (fm, fs, tt)) in enumerate(zip(SEEDS, values)):
            rid = f"r1_{traffic}_{ego}_r{'na' if rng == 'n/a' else rng}_s{seed}"
            failed = (traffic, ego, rng, seed) == failing_seed
            runs.append({
                "run_id": rid, "route": "r1", "traffic": traffic, "automated_ids": " ".join(automated[traffic]),
                "ego_controller": ego, "v2i_range_m": rng, "seed": seed,
                "status": "integrity_failed" if failed else "ok", "exit_code": 3 if failed else 0,
                "ego_fuel_midsuv_g": fm, "ego_fuel_sumo_g": fs, "ego_travel_time_s": tt, "ego_stops": 0,
                "ego_reached_end": 1, "collisions": 1 if failed else 0, "red_violations": 0,
                "integrity_ok": 0 if failed else 1, "simulated_s": 200.0, "wall_s": 2.0, "real_time_factor": 100.0,
                "worker_wall_s": 3.0, "run_dir": os.path.join(d, "runs", rid),
                "log": os.path.join(d, "runs", rid, "worker.log"), "controller_variant": "",
                "av_time_headway_s": "0.000", "cav_tuning": "auto"})
            behind_automated = "1" in automated[traffic]
            f2, tt2 = (follower or {}).get((traffic, ego, rng), [(54.0 if behind_automated else 60.0, 100.0)] * 3)[i]
            # the follower of the automated vehicle saves 10 % by default
            for vid, kind, f, t in [("1", "cav" if behind_automated else "hv", 50.0, 100.0), ("2", "hv", f2, tt2),
                                    ("ego", ego, fm, tt)]:
                vehicles.append({
                    "run_id": rid, "route": "r1", "traffic": traffic, "ego_controller": ego, "v2i_range_m": rng,
                    "seed": seed, "vehicle_id": vid, "kind": kind, "window_complete": 1, "fuel_midsuv_g": f,
                    "fuel_sumo_g": 2 * f, "travel_time_s": t, "stops": 0,
                    "collisions": 0, "red_violations": 0, "controller_variant": ""})
    for name, cols, rows in [("runs.csv", RUN_COLUMNS, runs), ("vehicles.csv", VEHICLE_COLUMNS, vehicles)]:
        with open(os.path.join(d, name), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=cols)
            w.writeheader()
            w.writerows(rows)
    scenario = {"road": {"stop_sign_m": 1170.0}, "start_signal": {"position_m": 170.0}}
    egos = list(dict.fromkeys(e for _, e, _ in cells))
    ranges = sorted({float(r) for _, _, r in cells if r != "n/a"})
    meta = {"matrix": {"name": "fixture",
                       "routes": [{"name": "r1", "scenario_file": "r1.yaml", "scenario": scenario}],
                       "traffic": traffic_levels, "ego_controllers": egos, "v2i_ranges_m": ranges, "seeds": SEEDS,
                       "plot_seeds": [], "output_dir": d, "controller_variants": []},
            "versions": {"ecovil": "test", "git_revision": "0000000", "build_type": "Debug"}}
    with open(os.path.join(d, "sweep.json"), "w") as f:
        json.dump(meta, f)
    return d


def row(path, **match):
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if all(r[k] == v for k, v in match.items())]
    assert len(rows) == 1, (match, rows)
    return rows[0]


@pytest.fixture()
def sweep_dir(tmp_path):
    return write_fixture(str(tmp_path / "sweep"))


def test_main_writes_paired_saving_with_its_interval(sweep_dir):
    out = subprocess.run([sys.executable, os.path.join(TOOLS, "report.py"), sweep_dir], capture_output=True,
                         text=True, timeout=100)
    assert out.returncode == 0, out.stderr
    table = os.path.join(sweep_dir, "report", "savings_vs_hv_baseline.csv")
    av = row(table, traffic="none", ego_controller="av")
    assert av["n_seeds"] == "3"
    assert float(av["fuel_saving_midsuv_pct_mean"]) == pytest.approx(10.0, abs=0.01)
    assert float(av["fuel_saving_sumo_pct_mean"]) == pytest.approx(10.0, abs=0.01)
    assert 0.0 < float(av["fuel_saving_midsuv_pct_ci_lo"]) < 10.0 < float(av["fuel_saving_midsuv_pct_ci_hi"])
    assert av["travel_time_flag"] == ""
    cav = row(table, traffic="none", ego_controller="cav", v2i_range_m="300")
    assert float(cav["fuel_saving_midsuv_pct_mean"]) == pytest.approx(20.0, abs=0.01)
    assert float(cav["travel_time_change_s_mean"]) == pytest.approx(20.0)
    assert cav["travel_time_flag"] == "⚠ slower"

    md = open(os.path.join(sweep_dir, "report", "report.md")).read()
    av_line = next(line for line in md.splitlines() if line.startswith("| AV / none |"))
    cav_line = next(line for line in md.splitlines() if line.startswith("| CAV / none / 300 m |"))
    assert "⚠" not in av_line and "⚠ slower" in cav_line
    assert "All 12 runs pass." in md
    findings = json.load(open(os.path.join(sweep_dir, "report", "fidelity.json")))
    alone = [f for f in findings if f["finding"] == "automation alone saves fuel"]
    assert [f["verdict"] for f in alone] == ["holds"]
    # CAV vs AV: 1 - 0.8/0.9 = 11.1 % more saving, 20 s slower
    cav_av = row(os.path.join(sweep_dir, "report", "cav_vs_av.csv"), traffic="none", v2i_range_m="300")
    assert float(cav_av["fuel_saving_midsuv_pct_mean"]) == pytest.approx(100 * (1 - 80 / 90), abs=0.05)
    per_vehicle = row(os.path.join(sweep_dir, "report", "per_vehicle_improvement.csv"), vehicle_id="2")
    assert float(per_vehicle["improvement_midsuv_pct_mean"]) == pytest.approx(10.0)


def test_integrity_section_lists_a_failing_run_and_keeps_it_out_of_the_pairs(tmp_path):
    d = write_fixture(str(tmp_path / "sweep"), failing_seed=("none", "av", "n/a", 2))
    sw = report.Sweep(d)
    out = os.path.join(d, "report")
    os.makedirs(out)
    md = []
    report.section_integrity(sw, md, out)
    text = "\n".join(md)
    assert "**1 of 12 runs fail**" in text and "r1_none_av_rna_s2" in text
    per_route = report.section_savings(sw, md, out, [])
    av = dict(per_route["r1"])[("none", "av", "n/a", "", "")]
    assert av["midsuv"]["n"] == 2  # seed 2 dropped from the pairing, not from the listing


def test_every_section_is_a_function_called_by_main():
    src = open(os.path.join(TOOLS, "report.py")).read()
    main = src[src.index("def main():"):]
    main = main[:main.index("\ndef ")]
    sections = [line.split("(")[0][4:] for line in src.splitlines() if line.startswith("def section_")]
    assert len(sections) >= 10
    for s in sections:
        assert f"{s}(" in main or f" {s}," in main, s  # called, or run through add_section


# ---- issue 24 items 2, 6 and issue 19's network section ------------------------------------------

def rewrite_runs(d, edit):
    """Applies edit(rows) -> rows to runs.csv (columns kept; new keys become columns at the end)."""
    path = os.path.join(d, "runs.csv")
    rows = report.read_csv(path)
    rows = edit(rows)
    cols = list(rows[0].keys())
    for r in rows:
        cols += [k for k in r if k not in cols]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)


def with_variants(d):
    """The fixture as a two-variant matrix (the once-only rule of experiment/sweep_matrix.cpp): the HV ego behind
    all-human traffic ran once under th1, every other cell under th1 and th05; th05's AV saves 20 %, th1's 10 %."""
    def edit(rows):
        out = []
        for r in rows:
            base = r["traffic"] == "none" and r["ego_controller"] == "hv"
            for variant in (["th1"] if base else ["th1", "th05"]):
                x = dict(r)
                x["controller_variant"] = variant
                x["run_id"] = r["run_id"] + "_" + variant
                if variant == "th05" and r["ego_controller"] == "av" and r["traffic"] == "none":
                    hv = next(h for h in rows if h["traffic"] == "none" and h["ego_controller"] == "hv" and
                              h["seed"] == r["seed"])
                    x["ego_fuel_midsuv_g"] = 0.8 * float(hv["ego_fuel_midsuv_g"])
                out.append(x)
        return out
    rewrite_runs(d, edit)
    with open(os.path.join(d, "sweep.json")) as f:
        meta = json.load(f)
    meta["matrix"]["controller_variants"] = [{"name": "th1", "overrides": ["controllers.av.time_headway_s=1"]},
                                             {"name": "th05", "overrides": ["controllers.av.time_headway_s=0.5"]}]
    meta["matrix"]["run_key"] = report.DEFAULT_RUN_KEY
    with open(os.path.join(d, "sweep.json"), "w") as f:
        json.dump(meta, f)
    return d


def test_the_report_of_two_controller_variants_shows_both_and_never_merges_them(sweep_dir):
    with_variants(sweep_dir)
    out = subprocess.run([sys.executable, os.path.join(TOOLS, "report.py"), sweep_dir], capture_output=True,
                         text=True, timeout=100)
    assert out.returncode == 0, out.stderr
    table = os.path.join(sweep_dir, "report", "savings_vs_hv_baseline.csv")
    th1 = row(table, traffic="none", ego_controller="av", controller_variant="th1")
    th05 = row(table, traffic="none", ego_controller="av", controller_variant="th05")
    assert float(th1["fuel_saving_midsuv_pct_mean"]) == pytest.approx(10.0, abs=0.01)
    assert float(th05["fuel_saving_midsuv_pct_mean"]) == pytest.approx(20.0, abs=0.01)
    assert th05["n_seeds"] == "3"  # paired with the baseline that ran once, under th1
    md = open(os.path.join(sweep_dir, "report", "report.md")).read()
    assert "| AV / none / th1 |" in md and "| AV / none / th05 |" in md


def test_two_rows_with_one_run_key_are_refused(sweep_dir):
    rewrite_runs(sweep_dir, lambda rows: rows + [dict(rows[0], run_id="copy_of_first")])
    out = subprocess.run([sys.executable, os.path.join(TOOLS, "report.py"), sweep_dir], capture_output=True,
                         text=True, timeout=100)
    assert out.returncode == 2
    assert "runs.csv: run key: rows r1_none_hv_rna_s1 and copy_of_first share the key" in out.stderr
    assert not os.path.exists(os.path.join(sweep_dir, "report", "report.md"))


def test_fuel_economy_gain_is_baseline_over_fuel_minus_one():
    assert report.economy_gain_pct(100.0, 70.0) == pytest.approx(42.857, abs=1e-3)  # a 30 % saving
    assert report.saving_pct(100.0, 70.0) == pytest.approx(30.0)
    assert report.economy_gain_pct(100.0, 40.0) == pytest.approx(150.0)  # above 100 % as in the paper
    assert math.isnan(report.economy_gain_pct(100.0, 0.0))


def test_savings_table_and_fidelity_carry_the_economy_gain_and_say_which_the_paper_uses(sweep_dir):
    out = subprocess.run([sys.executable, os.path.join(TOOLS, "report.py"), sweep_dir], capture_output=True,
                         text=True, timeout=100)
    assert out.returncode == 0, out.stderr
    cav = row(os.path.join(sweep_dir, "report", "savings_vs_hv_baseline.csv"), traffic="none",
              ego_controller="cav")
    # 20 % less fuel = 25 % more distance per fuel
    assert float(cav["fuel_saving_midsuv_pct_mean"]) == pytest.approx(20.0, abs=0.01)
    assert float(cav["fuel_economy_gain_midsuv_pct_mean"]) == pytest.approx(25.0, abs=0.01)
    md = open(os.path.join(sweep_dir, "report", "report.md")).read()
    fidelity = md[md.index("## Fidelity"):]
    assert "the paper reports *fuel economy improvement*" in fidelity
    assert "economy gain MidSUV [%]" in fidelity


def with_network(d, shares):
    """Network columns as an imported corridor's runs write them, the fixture's cells once per share: fuel per
    vehicle 40 g at share 0 and 40 * (1 - share) g above, travel time 60 s + seed."""
    def edit(rows):
        out = []
        for r in rows:
            for share in shares:
                x = dict(r)
                x["demand_automated_share"] = share
                x["run_id"] = r["run_id"] + "_share" + share
                f = 40.0 * (1.0 - float(share))
                x.update({"network_demand_vehicles": "100", "network_hosted_vehicles": "0",
                          "network_fuel_sumo_g_per_vehicle": f, "network_fuel_sumo_g_per_km": 2 * f,
                          "network_travel_time_s_per_vehicle": 60.0 + int(r["seed"]) + float(share),
                          "network_time_loss_s_per_vehicle": 5.0})
                out.append(x)
        return out
    rewrite_runs(d, edit)
    return d


def test_network_section_compares_each_share_with_the_same_demand_at_share_zero(sweep_dir):
    with_network(sweep_dir, ["0", "0.25"])
    out = subprocess.run([sys.executable, os.path.join(TOOLS, "report.py"), sweep_dir], capture_output=True,
                         text=True, timeout=100)
    assert out.returncode == 0, out.stderr
    table = os.path.join(sweep_dir, "report", "network_imported.csv")
    r = row(table, traffic="none", ego_controller="hv", demand_automated_share="0.25")
    assert r["n_seeds"] == "3"
    assert float(r["fuel_sumo_g_per_vehicle_change_vs_share0_pct_mean"]) == pytest.approx(-25.0)
    assert float(r["fuel_sumo_g_per_km_change_vs_share0_pct_mean"]) == pytest.approx(-25.0)
    assert float(r["travel_time_s_per_vehicle_change_vs_share0_s_mean"]) == pytest.approx(0.25)
    md = open(os.path.join(sweep_dir, "report", "report.md")).read()
    assert "## Network-wide (imported corridors)" in md


def test_network_section_is_left_out_for_generated_corridors(sweep_dir):
    out = subprocess.run([sys.executable, os.path.join(TOOLS, "report.py"), sweep_dir], capture_output=True,
                         text=True, timeout=100)
    assert out.returncode == 0, out.stderr
    assert "Network-wide (imported corridors)" not in open(os.path.join(sweep_dir, "report", "report.md")).read()


# ---- section_cav_q: cav vs a CAV variant (cav-q, cav-fuel), its paragraph and the followers -----------------

CAV_BASE = [(100.0, 200.0, 120.0), (110.0, 220.0, 121.0), (90.0, 180.0, 119.0)]


def scaled(values, factors, dt=0.0):
    """CAV_BASE-like per-seed (fuel MidSUV g, SUMO g, travel time s) with fuels times factors[i], time + dt."""
    return [(fm * k, fs * k, tt + dt) for (fm, fs, tt), k in zip(values, factors)]


def variant_fixture(d, kind, hv_ego_behind_variant=True):
    """cav vs `kind` at ranges 0, 150, 300 m behind none / partial (vehicle 1 automated), and the HV ego behind
    partial vs partial-<kind> (vehicle 1 of `kind`). Ego saving of kind vs cav per seed: 0 at range 0 (both the AV),
    none/150 m 20, 19, 21 % (the best cell), none/300 m 5, 4, 6 %, partial/150 m -5, -6, -4 % (kind uses more),
    partial/300 m 3, -3, 0 % (CI spans 0). Followers (vehicle 2 and the ego) behind partial-<kind>: 2 % less fuel
    and +1 s at 150 m, 8 % less and +12 s (flagged) at 300 m."""
    level = f"partial-{kind.split('-')[1]}"
    traffic = TRAFFIC + [{"name": level, "automated_ids": [1], "controller": kind}]
    factors = {("none", "150"): [0.80, 0.81, 0.79], ("none", "300"): [0.95, 0.96, 0.94],
               ("partial", "150"): [1.05, 1.06, 1.04], ("partial", "300"): [0.97, 1.03, 1.0]}
    cells = {("none", "hv", "n/a"): CAV_BASE}
    for t in ("none", "partial"):
        for rng in ("0", "150", "300"):
            cells[(t, "cav", rng)] = CAV_BASE
            cells[(t, kind, rng)] = scaled(CAV_BASE, factors.get((t, rng), [1.0] * 3))
    follower = {}
    for rng, k, dt in [("150", 0.98, 1.0), ("300", 0.92, 12.0)]:
        cells[("partial", "hv", rng)] = CAV_BASE
        if hv_ego_behind_variant:
            cells[(level, "hv", rng)] = scaled(CAV_BASE, [k] * 3, dt)
            follower[(level, "hv", rng)] = [(54.0 * k, 100.0 + dt)] * 3
    write_fixture(d, ego=cells, traffic=traffic, follower=follower)
    return level


def cav_variant_section(d, kind):
    """section_cav_q's lines for `kind` on the sweep in d."""
    sw = report.Sweep(d)
    out = os.path.join(d, "report")
    os.makedirs(out, exist_ok=True)
    md = []
    report.section_cav_q(sw, md, out, kind)
    return "\n".join(md)


@pytest.mark.parametrize("kind", ["cav-fuel", "cav-q"])
def test_the_cav_variant_paragraph_names_the_best_cell_and_counts_from_the_stats(tmp_path, kind):
    d = str(tmp_path / "sweep")
    level = variant_fixture(d, kind)
    text = cav_variant_section(d, kind)
    para = next(line for line in text.splitlines() if line.startswith(f"Where {kind} helps on r1: "))
    assert text.index("| 300 m |") < text.index(para)  # after the route's tables
    sw = report.Sweep(d)
    best = report.comparison(sw, "r1", ("none", "cav", "150", "", ""), ("none", kind, "150", "", ""))
    assert best["midsuv"]["mean"] == pytest.approx(20.0)
    assert (f"the ego saves the most MidSUV fuel at none / 150 m: {report.fmt(best['midsuv'])} %, travel-time "
            f"change {report.fmt(best['tt'])} s.") in para
    assert ("Of 6 cells, 2 save fuel with a 95 % CI entirely above 0 and 1 uses more fuel "
            f"({kind} worse) with a CI entirely below 0 (partial / 150 m); 2 show no difference (range 0: both are "
            "the AV) and 1 has a CI that includes 0 (or n = 1).") in para
    assert (f"The HV followers behind {level} ({kind}) save 5.0 % fuel relative to partial (cav) on average over "
            "2 ranges, with a mean travel-time change of 6.5 s; their largest saving is at 300 m: 8.0 [8.0, 8.0] %, "
            "travel-time change 12.0 [12.0, 12.0] s.") in para
    assert ("The followers' saving comes with a longer travel time: 6.5 s on average over the ranges, up to 12.0 s "
            "at 300 m (flagged ⚠ slower at 300 m).") in para


def test_without_hv_ego_runs_the_followers_comparison_is_one_sentence_not_an_empty_table(tmp_path):
    d = str(tmp_path / "sweep")
    variant_fixture(d, "cav-fuel", hv_ego_behind_variant=False)
    out = subprocess.run([sys.executable, os.path.join(TOOLS, "report.py"), d], capture_output=True, text=True,
                         timeout=100)
    assert out.returncode == 0, out.stderr
    md = open(os.path.join(d, "report", "report.md")).read()
    section = md[md.index("## Fuel-aware CAV (cav-fuel)"):]
    section = section[:section.index("\n## ")]
    followers = section[section.index("### r1: HV followers behind partial-fuel (cav-fuel) vs partial (cav)"):]
    followers = followers[:followers.index("\n### ")]
    assert ("No HV-ego runs with both `partial-fuel` and `partial` in this sweep: no follower comparison."
            in followers)
    assert "| range |" not in followers and "Followers: the human vehicles" not in followers
    assert "Where cav-fuel helps on r1: the ego saves the most MidSUV fuel at none / 150 m" in section
    assert "The HV followers behind" not in section
    assert {r["who"] for r in report.read_csv(os.path.join(d, "report", "cav_fuel.csv"))} == {"ego"}
