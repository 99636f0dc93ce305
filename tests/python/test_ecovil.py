"""The Python module: planner in/out, strict inputs, a real SUMO run, run and sweep loaders."""

import json
import math
import os
import shutil

import pytest

import ecovil

SRC = os.environ["ECOVIL_SOURCE_DIR"]
# The synthetic route's four signals (SCENARIOS.md, `ecovil plan`), stop sign at 1500 m.
SIGNALS = [dict(position_m=p, cycle_s=90, green_onset_s=g, green_s=46, amber_s=5)
           for p, g in [(300, 57), (600, 47), (900, 73), (1200, 59)]]
FROM_REST = dict(t_s=0, s_m=0, v_mps=0)


def plan_from_rest(**tuning):
    return ecovil.plan(SIGNALS, FROM_REST, dict(v2i_range_m=1500, **tuning), stop_sign_m=1500,
                       sample_s=0.5)


def test_plan_returns_entering_times_inside_the_selected_green_windows():
    p = plan_from_rest(r_des=0.9, dt_des_s=5, dt_fea_s=20)
    assert p["status"] == "solved" and p["usable"] and p["source"] == "trajectory"
    assert p["position_m"] == [300, 600, 900, 1200, 1500]
    t, v = p["t_enter_s"], p["v_enter_mps"]
    assert len(t) == len(v) == 5
    assert all(a < b for a, b in zip(t, t[1:]))  # crossing order
    for (start, end), ti in zip(p["green_windows_s"], t):
        assert start - 1e-6 <= ti <= end + 1e-6  # each crossing in its window
    assert v[-1] == pytest.approx(0.0, abs=1e-6)  # at rest at the stop sign
    assert all(0.0 <= vi <= 17.8 + 1e-3 for vi in v)
    assert 0.0 < p["a_ref_mps2"] <= 2.0  # pulling away from rest
    traj = p["trajectory"]
    assert traj["t_s"][0] == 0 and traj["t_s"][-1] == pytest.approx(t[-1])
    assert traj["s_m"][-1] == pytest.approx(1500, abs=1e-3)


def test_tuning_changes_the_plan_as_in_planner_md():
    slow = plan_from_rest(r_des=0.7)
    fast = plan_from_rest(r_des=0.9)
    assert slow["t_enter_s"][-1] > fast["t_enter_s"][-1]  # lower desired speed, later arrival


def test_a_leader_close_ahead_limits_a_ref():
    state = dict(t_s=0, s_m=0, v_mps=10)
    free = ecovil.plan(SIGNALS, state, dict(v2i_range_m=1500), stop_sign_m=1500)
    led = ecovil.plan(SIGNALS, state, dict(v2i_range_m=1500), stop_sign_m=1500,
                      leader=dict(position_m=12, speed_mps=2, accel_mps2=-1))
    assert led["a_ref_mps2"] < free["a_ref_mps2"]
    assert led["a_ref_mps2"] == pytest.approx(led["a_cf_mps2"]) or led["a_ref_mps2"] == -4.5


def test_explicit_green_windows_are_accepted():
    p = ecovil.plan([dict(position_m=200, windows=[(10, 30), (60, 80)])],
                    dict(t_s=0, s_m=0, v_mps=12), dict(v2i_range_m=500), stop_sign_m=400)
    assert p["usable"]
    assert 10 <= p["t_enter_s"][0] <= 30 or 60 <= p["t_enter_s"][0] <= 80


@pytest.mark.parametrize("kwargs, message", [
    (dict(tuning=dict(r_dse=0.9)), "unknown key 'r_dse'"),
    (dict(tuning=dict(r_des=float("nan"))), "'r_des' must be finite"),
    (dict(state=dict(s_m=0)), "missing key 'v_mps'"),
    (dict(signals=[dict(position_m=1, cycle_s=0, green_onset_s=0, green_s=1, amber_s=1)]),
     "needs cycle_s > 0"),
    (dict(signals=[dict(position_m=1, windows=[(5, 2)])]), "end_s > start_s"),
])
def test_bad_inputs_raise_value_error_naming_the_key(kwargs, message):
    args = dict(signals=SIGNALS, state=FROM_REST, tuning={})
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        ecovil.plan(**args)


def test_version_and_data_dir_of_the_build_tree_module():
    assert ecovil.__version__.count(".") == 2
    assert "git" in ecovil.version()
    assert os.path.samefile(ecovil.data_dir(), SRC)  # build-tree module: the source tree's scripts


def test_run_scenario_runs_sumo_and_loads_the_run(tmp_path):
    run = ecovil.run_scenario(os.path.join(SRC, "scenarios/synthetic.yaml"), out_dir=tmp_path / "r",
                              ego_controller="cav", pandas=False)
    s = run["summary"]
    assert s["ego_controller"] == "cav" and s["integrity"]["ok"]
    assert run["config"]["scenario"]["name"] == "synthetic"
    traj = run["trajectories"]
    assert isinstance(traj, dict)  # plain columns without pandas
    n = len(traj["time_s"])
    assert n > 1000 and all(len(col) == n for col in traj.values())
    ego = [v for k, v in zip(traj["kind"], traj["speed_mps"]) if k == "cav"]
    assert ego and max(ego) <= 17.8 + 0.5
    # The same run again through load_run: identical summary (deterministic for the seed).
    again = ecovil.run_scenario(os.path.join(SRC, "scenarios/synthetic.yaml"),
                                out_dir=tmp_path / "r2", ego_controller="cav", pandas=False)
    assert again["summary"] == s


def test_bad_scenario_file_raises_with_file_and_key(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(os.path.join(SRC, "scenarios/synthetic.yaml")).read()
                   .replace("step_ms: 100", "step_ms: -5"))
    with pytest.raises(RuntimeError, match="bad.yaml: step_ms"):
        ecovil.run_scenario(bad, out_dir=tmp_path / "x")


def test_load_sweep_reads_tables_and_runs(tmp_path):
    # A sweep directory as `ecovil sweep` writes it (tables copied from a fake run).
    d = tmp_path / "sweep"
    (d / "runs" / "a").mkdir(parents=True)
    (d / "runs.csv").write_text("run_id,route,seed,wall_s,status\na,peachtree,1,,ok\nb,peachtree,2,1.5,error\n")
    (d / "vehicles.csv").write_text("run_id,vehicle_id,fuel_midsuv_g\na,1,12.5\n")
    (d / "sweep.json").write_text(json.dumps({"runs": {"total": 2}}))
    (d / "runs" / "a" / "summary.json").write_text(json.dumps({"ego": {}, "integrity": {}}))
    s = ecovil.load_sweep(d, pandas=False, runs=True)
    assert s["runs"]["run_id"] == ["a", "b"]
    assert s["runs"]["seed"] == [1, 2] and s["runs"]["wall_s"] == [None, 1.5]
    assert s["vehicles"]["fuel_midsuv_g"] == [12.5]
    assert s["sweep"]["runs"]["total"] == 2
    assert list(s["run_dirs"]) == ["a"]
    with pytest.raises(FileNotFoundError, match="not a sweep directory"):
        ecovil.load_sweep(tmp_path)
    with pytest.raises(FileNotFoundError, match="no summary.json"):
        ecovil.load_run(tmp_path)


def test_load_sweep_uses_pandas_when_installed(tmp_path):
    pd = pytest.importorskip("pandas")
    d = tmp_path / "s"
    d.mkdir()
    (d / "runs.csv").write_text("run_id,seed\na,1\n")
    (d / "vehicles.csv").write_text("run_id\na\n")
    (d / "sweep.json").write_text("{}")
    assert isinstance(ecovil.load_sweep(d)["runs"], pd.DataFrame)


# Issue 24, item 13: plan() at huge times, tiny sample steps, bad window types, NUL in paths.
def test_plan_at_a_huge_time_returns_instead_of_hanging():
    # MakePeriodicSpat's round-off guard looped for ever once a cycle fell below the clock's
    # resolution (t_s >= ~1.2e18, onset + cycle == onset), with the GIL held.
    for t_s in (1.2e18, 1e300):
        p = ecovil.plan(SIGNALS, dict(t_s=t_s, s_m=0, v_mps=10), dict(v2i_range_m=1500),
                        stop_sign_m=1500)
        assert p["status"]
    # Large but representable times keep their windows (the selected one is still to come).
    p = ecovil.plan(SIGNALS[:1], dict(t_s=1e9, s_m=0, v_mps=10), dict(v2i_range_m=1500))
    start, end = p["green_windows_s"][0]
    assert p["usable"] and 1e9 - 51 < start < end < 1e9 + 90 + 51


def test_plan_refuses_a_sample_step_that_would_allocate_without_bound():
    with pytest.raises(ValueError, match="sample_s"):
        ecovil.plan(SIGNALS, FROM_REST, dict(v2i_range_m=1500), stop_sign_m=1500, sample_s=1e-300)
    ok = ecovil.plan(SIGNALS, FROM_REST, dict(v2i_range_m=1500), stop_sign_m=1500, sample_s=0.01)
    assert ok["trajectory"]["t_s"][-1] == pytest.approx(ok["t_enter_s"][-1])


@pytest.mark.parametrize("windows", [5, "ab", [5], [("a", "b")], [(1, 2, 3)], [None], [{1: 2}],
                                     [(True, 3)]])
def test_bad_window_types_raise_value_error(windows):
    with pytest.raises(ValueError, match="windows"):
        ecovil.plan([dict(position_m=200, windows=windows)], dict(t_s=0, s_m=0, v_mps=12),
                    dict(v2i_range_m=500))


def test_a_nul_in_a_path_is_refused_not_truncated(tmp_path):
    scenario = os.path.join(SRC, "scenarios/synthetic.yaml")
    with pytest.raises(ValueError, match="out_dir: contains a NUL"):
        ecovil.run_scenario(scenario, out_dir=str(tmp_path / "a") + "\0b")
    with pytest.raises(ValueError, match="scenario_file: contains a NUL"):
        ecovil.run_scenario(scenario + "\0x", out_dir=tmp_path / "c")
    assert not (tmp_path / "a").exists()


@pytest.mark.parametrize("kwargs, message", [
    (dict(v2i_range_m=float("nan")), "run_scenario: v2i_range_m: nan is not a number"),
    (dict(v2i_range_m=-1.0), "v2i_range_m: -1 is not a number in 0 .. 10000"),
    (dict(seed=-1), "run_scenario: seed: -1 is not in 0 .. 2147483647"),
    (dict(ego_controller="pilot"), "ego_controller: unknown controller 'pilot'"),
])
def test_run_scenario_overrides_are_checked_by_the_shared_function(tmp_path, kwargs, message):
    with pytest.raises(ValueError, match=message):
        ecovil.run_scenario(os.path.join(SRC, "scenarios/synthetic.yaml"),
                            out_dir=tmp_path / "r", **kwargs)
    assert not (tmp_path / "r").exists()


def test_run_scenario_takes_the_set_list_and_no_automated_of_ecovil_run(tmp_path):
    scenario = os.path.join(SRC, "scenarios/synthetic.yaml")
    with pytest.raises(ValueError, match="no_automated: excludes automated_ids"):
        ecovil.run_scenario(scenario, out_dir=tmp_path / "x", automated_ids=[1], no_automated=True)
    with pytest.raises(RuntimeError, match="max_duration_s"):
        ecovil.run_scenario(scenario, out_dir=tmp_path / "y", overrides=["max_duration_s=nan"])
    run = ecovil.run_scenario(scenario, out_dir=tmp_path / "r", pandas=False, no_automated=True,
                              overrides=["max_duration_s=20", "controllers.stop_sign_wait_s=1.5"])
    cfg = run["config"]["scenario"]
    assert cfg["max_duration_s"] == 20 and cfg["controllers"]["stop_sign_wait_s"] == 1.5
    assert run["summary"]["simulated_s"] <= 20 + 1e-9
