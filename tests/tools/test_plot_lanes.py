"""tools/plot_timespace.py and tools/plot_run.py on a two-lane run directory written here (issue 20):
one time-space panel per lane with each vehicle drawn where it drove, a lane row in the run panels,
and lane changes in the figures' JSON; a one-lane run (with or without the lane column) keeps one
panel and four rows."""
import csv
import json
import os
import subprocess
import sys

import pytest

pytest.importorskip("matplotlib")

SRC = os.environ.get("ECOVIL_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TOOLS = os.path.join(SRC, "tools")
HEADER = ["time_s", "vehicle_id", "kind", "s_m", "x_m", "y_m", "speed_mps", "accel_mps2", "fuel_midsuv_gps",
          "fuel_sumo_gps", "leader_id", "gap_m", "lane"]


def write_run(d, lanes, lane_column=True):
    sig = {"id": "start", "position_m": 50.0, "cycle_s": 60.0, "green_s": 25.0, "amber_s": 3.0, "red_s": 32.0,
           "green_onset_s": 10.0}
    cfg = {"scenario": {"name": "tiny", "seed": 3, "step_ms": 1000, "max_duration_s": 60,
                        "road": {"stop_sign_m": 400.0, "lanes": lanes}, "start_signal": sig, "signals": []},
           "derived": {"measurement_window": {"start_s": 10.0, "end_position_m": 390.0}}}
    with open(os.path.join(d, "config.json"), "w") as f:
        json.dump(cfg, f)
    header = HEADER if lane_column else HEADER[:-1]
    with open(os.path.join(d, "trajectories.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for t in range(0, 41):
            s = 10.0 * t
            # The ego stays right; human 1 overtakes it in the left lane from 10 s to 20 s.
            one_lane = 1 if (lanes > 1 and 10 <= t < 20) else 0
            rows = [[t, "ego", "cav", s, s, 0, 10.0, 0.0, 1.5, 1.4, "", -1, 0],
                    [t, "1", "hv", s - 5 + 2 * max(0, min(t, 20) - 10), s, 0, 12.0, 0.0, 1.0, 1.0, "", -1, one_lane]]
            for r in rows:
                w.writerow(r if lane_column else r[:-1])


def run(script, d):
    r = subprocess.run([sys.executable, os.path.join(TOOLS, script), d], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    with open(os.path.join(d, {"plot_timespace.py": "timespace.json", "plot_run.py": "run_panels.json"}[script])) as f:
        return json.load(f)


def svg_axes(d, name):
    with open(os.path.join(d, name + ".svg")) as f:
        return f.read().count('<g id="axes_')


def test_two_lanes_draw_a_panel_per_lane_with_each_vehicle_where_it_drove(tmp_path):
    d = str(tmp_path)
    write_run(d, lanes=2)
    drawn = run("plot_timespace.py", d)
    assert drawn["lanes"] == 2
    assert drawn["lane_panels"] == [{"lane": 0, "vehicles": ["1", "ego"]}, {"lane": 1, "vehicles": ["1"]}]
    assert drawn["lane_changes"] == {"ego": 0, "1": 2}
    assert svg_axes(d, "timespace") == 2
    with open(os.path.join(d, "timespace.svg")) as f:
        svg = f.read()
    assert "lane 0 (rightmost)" in svg and "lane 1" in svg

    panels = run("plot_run.py", d)
    assert panels["ego"]["lane_changes"] == 0
    assert svg_axes(d, "run_panels") == 10  # speed, acceleration, fuel rate, cumulative fuel, lane x 2
    with open(os.path.join(d, "run_panels.svg")) as f:
        assert "lane (0 = rightmost)" in f.read()


@pytest.mark.parametrize("lane_column", [True, False])
def test_one_lane_keeps_one_panel_and_four_rows(tmp_path, lane_column):
    d = str(tmp_path)
    write_run(d, lanes=1, lane_column=lane_column)
    drawn = run("plot_timespace.py", d)
    assert drawn["lanes"] == 1 and "lane_panels" not in drawn
    assert svg_axes(d, "timespace") == 1
    panels = run("plot_run.py", d)
    assert "lane_changes" not in panels["ego"]
    assert svg_axes(d, "run_panels") == 8


def test_a_lane_index_above_the_configured_count_widens_the_figure(tmp_path):
    # A run whose config does not say (an older config.json, an imported network): the data does.
    d = str(tmp_path)
    write_run(d, lanes=2)
    with open(os.path.join(d, "config.json")) as f:
        cfg = json.load(f)
    del cfg["scenario"]["road"]["lanes"]
    with open(os.path.join(d, "config.json"), "w") as f:
        json.dump(cfg, f)
    assert run("plot_timespace.py", d)["lanes"] == 2
