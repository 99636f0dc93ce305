"""tools/plot_timespace.py and tools/plot_run.py on a small run directory written here: what the
CAV ego planned (plans.csv) is drawn - the selected windows, the planned entering times, the V2I
onsets - and listed in the figures' JSON; the fuel axis follows the ego, not a human's spike."""
import csv
import json
import os
import subprocess
import sys

import pytest

pytest.importorskip("matplotlib")

SRC = os.environ.get("ECOVIL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TOOLS = os.path.join(SRC, "tools")
PLANS_HEADER = ("time_s,vehicle_id,kind,s_m,speed_mps,situation,r_des,dt_des_s,dt_fea_s,source,point,"
                "point_kind,signal_id,point_m,window_start_s,window_end_s,t_enter_s,v_enter_mps,final_time_s")


def signal(sid, pos):
    return {"id": sid, "position_m": pos, "cycle_s": 60.0, "green_s": 25.0, "amber_s": 3.0, "red_s": 32.0,
            "green_onset_s": 10.0}


def write_run(d, with_plans=True):
    cfg = {"scenario": {"name": "tiny", "seed": 3, "step_ms": 1000, "max_duration_s": 60,
                        "road": {"stop_sign_m": 400.0}, "start_signal": signal("start", 50.0),
                        "signals": [signal("s1", 250.0)]},
           "derived": {"measurement_window": {"start_s": 10.0, "end_position_m": 390.0}}}
    with open(os.path.join(d, "config.json"), "w") as f:
        json.dump(cfg, f)
    with open(os.path.join(d, "trajectories.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["time_s", "vehicle_id", "kind", "s_m", "x_m", "y_m", "speed_mps", "accel_mps2",
                    "fuel_midsuv_gps", "fuel_sumo_gps", "leader_id", "gap_m"])
        for t in range(0, 41):
            s = 10.0 * t
            w.writerow([t, "ego", "cav", s, s, 0, 10.0, 0.0, 1.5, 1.4, "", -1])
            # A human ahead whose fuel rate spikes to 40 g/s once.
            w.writerow([t, "1", "hv", s + 20, s + 20, 0, 10.0, 0.0, 40.0 if t == 12 else 1.0, 1.0, "", -1])
    if with_plans:
        with open(os.path.join(d, "plans.csv"), "w") as f:
            f.write(PLANS_HEADER + "\n")
            for t in range(0, 25):
                s = 10.0 * t
                rows = []
                if s < 50:
                    rows.append(("signal", "start", 50.0, 10.0, 36.0, 10.0 + 0.01 * t, 10.0))
                if s < 250:
                    rows.append(("signal", "s1", 250.0, 71.0, 96.0, 25.0, 10.5))
                rows.append(("virtual_point", "", 350.0, "", "", 35.0, 11.0))
                for i, (kind, sid, pos, ws, we, te, ve) in enumerate(rows):
                    f.write(f"{t}.000,ego,cav,{s:.3f},10.0000,none,0.900,5.000,20.000,solution,{i + 1},"
                            f"{kind},{sid},{pos:.3f},{ws},{we},{te:.3f},{ve:.4f},35.000\n")


def run(script, d, *args):
    """Runs a plot script on run directory d; returns the JSON of what it drew."""
    r = subprocess.run([sys.executable, os.path.join(TOOLS, script), d, *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with open(os.path.join(d, {"plot_timespace.py": "timespace.json", "plot_run.py": "run_panels.json"}[script])) as f:
        return json.load(f)


def test_timespace_draws_the_cav_egos_windows_entering_times_and_v2i_onsets(tmp_path):
    d = str(tmp_path)
    write_run(d)
    drawn = run("plot_timespace.py", d)
    assert drawn["ego_kind"] == "cav"
    assert drawn["replans"] == 25
    assert {(w["signal"], w["start_s"], w["end_s"]) for w in drawn["windows"]} == {("start", 10.0, 36.0),
                                                                                    ("s1", 71.0, 96.0)}
    # One replan per second: every replan here, each listing its signals' planned entering times.
    assert {e["signal"] for e in drawn["entering_times"]} == {"start", "s1"}
    assert len([e for e in drawn["entering_times"] if e["signal"] == "s1"]) == 25
    assert all(e["t_enter_s"] == 25.0 for e in drawn["entering_times"] if e["signal"] == "s1")
    # Both signals were in range from the first replan on.
    assert [(o["signal"], o["time_s"], o["ego_s_m"]) for o in drawn["v2i_onsets"]] == [("start", 0.0, 0.0),
                                                                                      ("s1", 0.0, 0.0)]
    assert drawn["planned_paths"][0]["points"][:3] == [[0.0, 0.0], [10.0, 50.0], [25.0, 250.0]]
    # The window ends when the ego reaches 390 m.
    assert drawn["measurement_window"]["ego_end_s"] == 39.0
    for ext in ("png", "svg"):
        assert os.path.getsize(os.path.join(d, "timespace." + ext)) > 1000
    with open(os.path.join(d, "timespace.svg")) as f:
        svg = f.read()
    assert "selected window" in svg and "V2I-range onset" in svg and "planned entering time" in svg


def test_timespace_of_a_run_without_plans_draws_no_controller(tmp_path):
    d = str(tmp_path)
    write_run(d, with_plans=False)
    drawn = run("plot_timespace.py", d)
    assert drawn["windows"] == [] and drawn["entering_times"] == [] and drawn["v2i_onsets"] == []


def test_run_panels_plan_against_driven_speed_and_the_fuel_axis_follows_the_ego(tmp_path):
    d = str(tmp_path)
    write_run(d)
    panels = run("plot_run.py", d)
    ego = panels["ego"]
    assert [p["signal"] for p in ego["planned_vs_driven"]] == ["start", "s1"]
    s1 = ego["planned_vs_driven"][1]
    assert s1["planned_at_onset_mps"] == 10.5 and s1["driven_mps"] == 10.0
    lo, hi = ego["fuel_rate_axis_gps"]
    assert hi == pytest.approx(1.65) and lo <= 0.0  # the human's 40 g/s spike does not set the scale
    # Without context lines the panels still draw (and the JSON is the same).
    assert run("plot_run.py", d, "--no-context")["ego"]["fuel_rate_axis_gps"] == [lo, hi]
