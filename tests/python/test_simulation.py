"""The step API (issue 23): a Simulation drives a full Peachtree run with a Python ego controller
(the example of docs/python.md, run as written) and ends with the integrity of the hosted hv and
av runs;
the process-wide one-simulation guard covers an open Simulation."""

import os
import re
import subprocess
import sys

import numpy as np
import pytest

import ecovil

SRC = os.environ["ECOVIL_SOURCE_DIR"]
PEACHTREE = os.path.join(SRC, "scenarios/peachtree.yaml")
SYNTHETIC = os.path.join(SRC, "scenarios/synthetic.yaml")


def docs_example():
    text = open(os.path.join(SRC, "docs/python.md")).read()
    blocks = re.findall(r"```python\n(.*?)```", text, re.S)
    assert len(blocks) == 1, "docs/python.md should hold exactly one python block"
    return blocks[0]


def ego_rows(run):
    traj = run["trajectories"]
    ego = traj["vehicle_id"] == "ego"
    return traj["time_s"][ego], traj["speed_mps"][ego], traj["s_m"][ego]


def test_the_documented_python_ego_completes_peachtree_like_the_hosted_hv(tmp_path):
    os.symlink(os.path.join(SRC, "scenarios"), tmp_path / "scenarios")
    r = subprocess.run([sys.executable, "-c", docs_example()], cwd=tmp_path, capture_output=True,
                       text=True, timeout=240)
    assert r.returncode == 0, r.stderr
    assert "integrity" in r.stdout
    py_run = ecovil.load_run(tmp_path / "runs" / "py-ego", pandas=False)
    hv_run = ecovil.run_scenario(PEACHTREE, out_dir=tmp_path / "hv", pandas=False)
    # The same integrity as the hosted hv run: no collision, no red-light violation, ego at the end.
    assert hv_run["summary"]["integrity"]["ok"]
    assert py_run["summary"]["integrity"] == hv_run["summary"]["integrity"]
    av_run = ecovil.run_scenario(PEACHTREE, out_dir=tmp_path / "av", ego_controller="av",
                                 pandas=False)
    assert py_run["summary"]["integrity"] == av_run["summary"]["integrity"]
    assert py_run["config"]["command_line"][-1] == "ego_controller=python"
    # A complete run: every output, the ego's rows to the window end.
    for f in ("summary.json", "trajectories.csv", "fcd.xml", "tripinfo.xml", "config.json"):
        assert (tmp_path / "runs" / "py-ego" / f).exists(), f
    t, v, s = ego_rows(py_run)
    assert len(t) > 1000 and np.all(np.diff(t) > 0)
    ego_metrics = [m for m in py_run["summary"]["vehicles"] if m["id"] == "ego"][0]
    assert ego_metrics["window_complete"] and ego_metrics["red_violations"] == 0
    assert s[-1] > s[0] + 1000  # drove the corridor
    # Python drove the ego, not SUMO's human model: never above the limit, and not the hv's run.
    assert v.max() <= 17.8 + 1e-6
    _, v_hv, _ = ego_rows(hv_run)
    assert len(v) != len(v_hv) or not np.allclose(v, v_hv)


def test_set_ego_accel_drives_the_ego_and_an_open_simulation_holds_the_process(tmp_path):
    with ecovil.Simulation(SYNTHETIC, out_dir=tmp_path / "s", ego_controller="python",
                           pandas=False) as sim:
        assert sim.python_ego and sim.step_s == pytest.approx(0.1)
        with pytest.raises(ecovil.SimulationActiveError, match="another simulation is running"):
            ecovil.run_scenario(SYNTHETIC, out_dir=tmp_path / "other")
        with pytest.raises(ecovil.SimulationActiveError):
            ecovil.Simulation(SYNTHETIC, out_dir=tmp_path / "other2")
        assert not (tmp_path / "other").exists()
        spat = sim.spat()
        assert spat and all(s["state"] in ("red", "amber", "green") for s in spat)
        assert [s["position_m"] for s in spat] == sorted(s["position_m"] for s in spat)
        sim.set_ego_accel(0.0)  # held at rest
        while sim.step() and sim.time_s < 20:
            pass
        assert sim.ego()["speed_mps"] == pytest.approx(0.0)
        sim.set_ego_accel(1.0)
        for _ in range(30):
            sim.step()
        assert sim.ego()["speed_mps"] == pytest.approx(3.0, abs=0.15)
        assert len(sim.vehicles()) >= 2 and sim.vehicles()[-1]["id"] == "ego"
    assert sim.result["summary"] and (tmp_path / "s" / "summary.json").exists()
    with pytest.raises(RuntimeError, match="the run is finished"):
        sim.step()
    # The process's simulation is free again.
    assert ecovil.run_scenario(SYNTHETIC, out_dir=tmp_path / "after", pandas=False,
                               overrides={"max_duration_s": 5})["summary"]


def test_a_failing_controller_raises_from_step_and_frees_the_process(tmp_path):
    def bad(view):
        raise KeyError("no such signal")

    with pytest.raises(KeyError, match="no such signal"):
        with ecovil.Simulation(SYNTHETIC, out_dir=tmp_path / "a", ego_controller="python") as sim:
            sim.set_ego_controller(bad)
            for _ in range(10000):
                sim.step()
    with pytest.raises(ValueError, match="acceleration must be finite"):
        with ecovil.Simulation(SYNTHETIC, out_dir=tmp_path / "b", ego_controller="python") as sim:
            sim.set_ego_controller(lambda view: float("nan"))
            for _ in range(10000):
                sim.step()
    assert not ecovil._ecovil._simulation_active()


def test_set_ego_accel_needs_a_python_ego(tmp_path):
    with ecovil.Simulation(SYNTHETIC, out_dir=tmp_path / "a", overrides=["max_duration_s=5"]) as sim:
        with pytest.raises(ValueError, match='ego_controller="python"'):
            sim.set_ego_accel(1.0)
        result = sim.run()
    assert result["summary"]["ego_controller"] == "hv"


def test_an_unknown_ego_controller_names_the_python_choice(tmp_path):
    with pytest.raises(ValueError, match="unknown controller 'pilot'.*also takes 'python'"):
        ecovil.Simulation(SYNTHETIC, out_dir=tmp_path / "a", ego_controller="pilot")
    assert not ecovil._ecovil._simulation_active() and not (tmp_path / "a").exists()


def test_a_simulation_dropped_unfinished_commits_nothing_and_frees_the_process(tmp_path):
    sim = ecovil.Simulation(SYNTHETIC, out_dir=tmp_path / "a", ego_controller="python")
    sim.set_ego_controller(lambda view: 0.3)
    for _ in range(5):
        sim.step()
    del sim
    assert not (tmp_path / "a" / "summary.json").exists()
    assert not ecovil._ecovil._simulation_active()
