"""tools/report.py's lanes views and its "Overtaking" section (issue 20) on a tiny fixture sweep with the
matrix's lanes axis: runs.csv / vehicles.csv with the `lanes` column experiment/sweep_tables.cpp adds, and a
sweep.json whose run key has "lanes" before the seed."""
import csv
import json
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
               "log,controller_variant,av_time_headway_s,cav_tuning,demand_automated_share,automated_share,"
               "lanes").split(",")
VEHICLE_COLUMNS = ("run_id,route,traffic,ego_controller,v2i_range_m,seed,vehicle_id,kind,window_complete,"
                   "fuel_midsuv_g,fuel_sumo_g,travel_time_s,stops,collisions,red_violations,overtaken_by,"
                   "controller_variant,demand_automated_share,lanes").split(",")
SEEDS = [1, 2, 3, 4]
# Vehicle 1 leads (not a follower), 2 is the automated one, 3 and the ego are its followers.
BASE_FUEL = {"1": 100.0, "3": 100.0, "ego": 100.0}


def write_fixture(d, followers, overtaken=None, recorded=True):
    """followers(lanes, traffic, seed) -> (fuel factor, travel time s) of vehicles 3 and ego against BASE_FUEL;
    overtaken(lanes, seed) -> how many humans overtook the automated vehicle 2 (vehicles.csv `overtaken_by`,
    empty when not recorded)."""
    os.makedirs(d, exist_ok=True)
    runs, vehicles = [], []
    for lanes in ("1", "2"):
        for traffic, rng in (("none", "n/a"), ("partial", "300")):
            for seed in SEEDS:
                rid = f"r1_{traffic}_hv_r{'na' if rng == 'n/a' else rng}_s{seed}_lanes{lanes}"
                factor, tt = followers(lanes, traffic, seed)
                ego_fuel = BASE_FUEL["ego"] * factor
                runs.append({
                    "run_id": rid, "route": "r1", "traffic": traffic,
                    "automated_ids": "2" if traffic == "partial" else "", "ego_controller": "hv",
                    "v2i_range_m": rng, "seed": seed, "status": "ok", "exit_code": 0,
                    "ego_fuel_midsuv_g": ego_fuel, "ego_fuel_sumo_g": ego_fuel, "ego_travel_time_s": tt,
                    "ego_stops": 0, "ego_reached_end": 1, "collisions": 0, "red_violations": 0, "integrity_ok": 1,
                    "simulated_s": 200.0, "wall_s": 2.0, "real_time_factor": 100.0, "worker_wall_s": 3.0,
                    "run_dir": os.path.join(d, "runs", rid), "log": os.path.join(d, "runs", rid, "worker.log"),
                    "controller_variant": "", "av_time_headway_s": "0.000", "cav_tuning": "auto",
                    "demand_automated_share": "", "automated_share": "0.3333" if traffic == "partial" else "0",
                    "lanes": lanes})
                for vid in ("1", "2", "3", "ego"):
                    auto = vid == "2" and traffic == "partial"
                    fuel = BASE_FUEL.get(vid, 80.0) * (factor if vid in ("3", "ego") else 1.0)
                    count = ""
                    if recorded and traffic == "partial" and overtaken is not None:
                        count = overtaken(lanes, seed) if vid == "2" else 0
                    vehicles.append({
                        "run_id": rid, "route": "r1", "traffic": traffic, "ego_controller": "hv",
                        "v2i_range_m": rng, "seed": seed, "vehicle_id": vid, "kind": "cav" if auto else "hv",
                        "window_complete": 1, "fuel_midsuv_g": fuel, "fuel_sumo_g": fuel,
                        "travel_time_s": tt if vid in ("3", "ego") else 100.0, "stops": 0, "collisions": 0,
                        "red_violations": 0, "overtaken_by": count, "controller_variant": "",
                        "demand_automated_share": "", "lanes": lanes})
    for name, cols, rows in [("runs.csv", RUN_COLUMNS, runs), ("vehicles.csv", VEHICLE_COLUMNS, vehicles)]:
        with open(os.path.join(d, name), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=cols)
            w.writeheader()
            w.writerows(rows)
    scenario = {"road": {"stop_sign_m": 1170.0}, "start_signal": {"position_m": 170.0},
                "traffic": {"virtual_vehicles": 3}}
    meta = {"matrix": {"name": "lanes-fixture",
                       "routes": [{"name": "r1", "scenario_file": "r1.yaml", "scenario": scenario}],
                       "traffic": [{"name": "none", "automated_ids": []}, {"name": "partial", "automated_ids": [2]}],
                       "ego_controllers": ["hv"], "v2i_ranges_m": [300.0], "v2i_range_labels": ["300"],
                       "seeds": SEEDS, "plot_seeds": [], "output_dir": d, "controller_variants": [],
                       "lanes": [1, 2], "run_key": report.DEFAULT_RUN_KEY[:-1] + ["lanes", "seed"]},
            "versions": {"ecovil": "test", "git_revision": "0000000", "build_type": "Debug"}}
    with open(os.path.join(d, "sweep.json"), "w") as f:
        json.dump(meta, f)
    return d


def overtaking(d):
    """Runs the section on the fixture's lanes views; returns (report lines, overtaking.csv rows by lanes)."""
    views = {n: report.Sweep(d, n) for n in report.Sweep(d).lane_counts}
    out = os.path.join(d, "report")
    os.makedirs(out, exist_ok=True)
    md = []
    report.section_overtaking(views, md, out)
    with open(os.path.join(out, "overtaking.csv"), newline="") as f:
        rows = {r["lanes"]: r for r in csv.DictReader(f)}
    return md, rows


# 1 lane: the followers use 10 % less fuel behind the automated vehicle at the same travel time (+-0.5 s by
# seed); 2 lanes: the all-human baseline itself differs (the followers use 1.2x the fuel, drive 90 s), and
# behind the automated vehicle they use 5 % more than that baseline (they overtook it).
def clean(lanes, traffic, seed):
    jitter = 0.002 * seed
    if lanes == "1":
        return (0.9 + jitter, 120.0 + 0.5 * (seed % 2)) if traffic == "partial" else (1.0, 120.0)
    return (1.2 * (1.05 + jitter), 90.0 + 0.5 * (seed % 2)) if traffic == "partial" else (1.2, 90.0)


def test_pairs_each_lane_count_with_its_own_all_human_run_and_gives_the_verdicts(tmp_path):
    d = write_fixture(str(tmp_path / "sweep"), clean, overtaken=lambda lanes, seed: 0 if lanes == "1" else seed)
    md, rows = overtaking(d)
    one, two = rows["1"], rows["2"]
    # Against the same lane count's baseline: 10 % saved on 1 lane, 5 % more fuel on 2 (mixing lanes would
    # give 1 - 1.26 / 1.0 = -26 % on 2 lanes).
    assert float(one["followers_fuel_saving_midsuv_pct_mean"]) == pytest.approx(-100 * (0.005 - 0.1), abs=1e-3)
    assert float(two["followers_fuel_saving_midsuv_pct_mean"]) == pytest.approx(-100 * (0.05 + 0.005), abs=1e-3)
    assert float(two["followers_travel_time_change_s_mean"]) == pytest.approx(0.25, abs=1e-3)
    assert one["n_seeds"] == two["n_seeds"] == "4"
    assert one["verdict"] == "holds"
    assert two["verdict"] == "does not hold"
    assert one["travel_time_flag"] == two["travel_time_flag"] == ""
    # The lane-count difference, paired by seed: (-5.5 - s 0.2) - (9.5 - s 0.2) = -15 %.
    assert float(two["fuel_saving_lanes2_minus_lanes1_pct_mean"]) == pytest.approx(-15.0, abs=1e-3)
    # Humans that overtook the automated vehicle 2: the seed's number on two lanes, mean 2.5.
    assert two["overtaken_by_per_automated_id"].startswith("2: 2.5 [")
    assert one["overtaken_by_per_automated_id"] == "2: 0.0 [0.0, 0.0]"
    text = "\n".join(md)
    assert "“Humans behind a few CAVs save fuel” on 2 lanes: does not hold in 1 of 1" in text
    assert "“Humans behind a few CAVs save fuel” on 1 lane: holds in 1 of 1" in text
    line = next(x for x in md if x.startswith("| partial"))
    assert "| 300 |" in line and "does not hold" in line and "holds" in line


def test_a_saving_bought_with_time_and_a_spanning_interval_are_said_so(tmp_path):
    def slow_or_noisy(lanes, traffic, seed):
        if traffic == "none":
            return (1.0, 120.0)
        if lanes == "1":
            return (0.9, 150.0 + seed)  # 10 % less fuel, ~32 s slower
        return ((0.9, 1.1, 0.95, 1.08)[seed - 1], 120.0)  # saving of either sign
    d = write_fixture(str(tmp_path / "sweep"), slow_or_noisy, overtaken=lambda lanes, seed: 1)
    md, rows = overtaking(d)
    assert rows["1"]["verdict"] == "holds, bought with time (⚠ slower)"
    assert rows["1"]["travel_time_flag"] == "⚠ slower"
    assert rows["2"]["verdict"] == "not significant"
    lo, hi = float(rows["2"]["followers_fuel_saving_midsuv_pct_ci_lo"]), float(
        rows["2"]["followers_fuel_saving_midsuv_pct_ci_hi"])
    assert lo < 0 < hi


def test_overtaking_counts_not_recorded_say_so(tmp_path):
    d = write_fixture(str(tmp_path / "sweep"), clean, recorded=False)
    md, rows = overtaking(d)
    assert rows["2"]["overtaken_by_per_automated_id"] == "not recorded"
    assert any("not recorded" in x for x in md)


def test_a_sweep_with_the_lanes_axis_reports_its_other_sections_on_one_lane_count(tmp_path):
    d = write_fixture(str(tmp_path / "sweep"), clean, overtaken=lambda lanes, seed: 1)
    sw = report.Sweep(d)
    assert sw.lane_counts == ["1", "2"] and sw.lanes == "1"
    assert len(sw.runs) == 8 and {r["lanes"] for r in sw.runs} == {"1"}
    assert len(report.Sweep(d, report.ALL_LANES).runs) == 16
    with pytest.raises(report.ReportError, match="no run on 3 lanes"):
        report.Sweep(d, 3)
    out = subprocess.run([sys.executable, os.path.join(TOOLS, "report.py"), d], capture_output=True, text=True,
                         timeout=100)
    assert out.returncode == 0, out.stderr
    text = open(os.path.join(d, "report", "report.md")).read()
    assert "## Overtaking" in text
    assert "All 16 runs pass." in text  # integrity over every lane count
    assert "Lanes (matrix axis): 1, 2. The sections below compare the runs on 1 lane" in text
    # The savings table holds the 1-lane pairing only (10 % less fuel, not the 2-lane -5 %).
    with open(os.path.join(d, "report", "savings_vs_hv_baseline.csv"), newline="") as f:
        hv = [r for r in csv.DictReader(f) if r["traffic"] == "partial"]
    assert len(hv) == 1 and float(hv[0]["fuel_saving_midsuv_pct_mean"]) == pytest.approx(9.5, abs=1e-3)


def test_without_the_lanes_axis_the_section_is_left_out_with_the_reason(tmp_path):
    d = write_fixture(str(tmp_path / "sweep"), clean, overtaken=lambda lanes, seed: 1)
    # The same sweep without the axis: only the 1-lane runs, no lanes column, the key without it.
    for name in ("runs.csv", "vehicles.csv"):
        rows = [r for r in report.read_csv(os.path.join(d, name)) if r["lanes"] == "1"]
        for r in rows:
            del r["lanes"]
        with open(os.path.join(d, name), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(rows[0]))
            w.writeheader()
            w.writerows(rows)
    with open(os.path.join(d, "sweep.json")) as f:
        meta = json.load(f)
    meta["matrix"]["run_key"] = report.DEFAULT_RUN_KEY
    del meta["matrix"]["lanes"]
    with open(os.path.join(d, "sweep.json"), "w") as f:
        json.dump(meta, f)
    sw = report.Sweep(d)
    assert sw.lane_counts == [] and sw.lanes is None and len(sw.runs) == 8
    out = subprocess.run([sys.executable, os.path.join(TOOLS, "report.py"), d], capture_output=True, text=True,
                         timeout=100)
    assert out.returncode == 0, out.stderr
    text = open(os.path.join(d, "report", "report.md")).read()
    assert "## Overtaking" not in text
    assert "Overtaking: humans behind a few (C)AVs on one lane and on several (needs the matrix's lanes axis" in text
