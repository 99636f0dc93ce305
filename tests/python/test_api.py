"""The package's API (issue 23): ConfigError importable, numpy trajectories, type stubs, overrides
as a dict, automated_controller, the one-simulation-per-process guard, help() covering every name."""

import ast
import inspect
import os
import pydoc
import threading

import numpy as np
import pytest

import ecovil

SRC = os.environ["ECOVIL_SOURCE_DIR"]
PKG = os.path.dirname(ecovil.__file__)
SYNTHETIC = os.path.join(SRC, "scenarios/synthetic.yaml")
PEACHTREE = os.path.join(SRC, "scenarios/peachtree.yaml")


def test_config_error_is_importable_and_a_runtime_error(tmp_path):
    from ecovil import ConfigError, SimulationActiveError
    assert issubclass(ConfigError, RuntimeError) and issubclass(SimulationActiveError, RuntimeError)
    assert "subclass of RuntimeError" in ecovil.__doc__
    with pytest.raises(ecovil.ConfigError, match="traffic.automated_controller: unknown controller 'pilot'"):
        ecovil.run_scenario(SYNTHETIC, out_dir=tmp_path / "r", automated_controller="pilot")


def test_plan_trajectory_is_numpy_arrays():
    p = ecovil.plan([dict(position_m=300, cycle_s=90, green_onset_s=57, green_s=46, amber_s=5)],
                    dict(t_s=0, s_m=0, v_mps=10), dict(v2i_range_m=500), stop_sign_m=600,
                    sample_s=0.5)
    traj = p["trajectory"]
    for key in ("t_s", "s_m", "v_mps", "a_mps2"):
        assert isinstance(traj[key], np.ndarray) and traj[key].dtype == np.float64
    assert np.all(np.diff(traj["t_s"]) > 0)


def test_read_table_numpy_columns(tmp_path):
    f = tmp_path / "t.csv"
    f.write_text("time_s,vehicle_id,kind,gap_m\n0.0,1,hv,\n0.1,2,cav,3.5\n")
    t = ecovil.read_table(f, pandas=False, numpy=True)
    assert t["time_s"].dtype == np.float64 and t["vehicle_id"].dtype == np.int64
    assert list(t["kind"]) == ["hv", "cav"]
    assert np.isnan(t["gap_m"][0]) and t["gap_m"][1] == 3.5


def test_run_scenario_dict_overrides_automated_controller_and_numpy_trajectories(tmp_path):
    run = ecovil.run_scenario(SYNTHETIC, out_dir=tmp_path / "r", pandas=False, automated_ids=[1],
                              automated_controller="av",
                              overrides={"max_duration_s": 30, "controllers.stop_sign_wait_s": 1.5})
    cfg = run["config"]["scenario"]
    assert cfg["max_duration_s"] == 30 and cfg["controllers"]["stop_sign_wait_s"] == 1.5
    assert cfg["traffic"]["automated_controller"] == "av"
    traj = run["trajectories"]
    assert isinstance(traj["time_s"], np.ndarray) and traj["time_s"].dtype == np.float64
    assert isinstance(traj["speed_mps"], np.ndarray)
    # vehicle_id holds "ego" too: a str column. At the default range "auto" would make vehicle 1
    # a CAV; automated_controller="av" makes it an AV.
    assert traj["vehicle_id"].dtype.kind == "U"
    kinds = set(traj["kind"][traj["vehicle_id"] == "1"])
    assert kinds == {"av"}


def test_overrides_dict_with_a_bad_key_names_it(tmp_path):
    with pytest.raises(ValueError, match="overrides: keys must be non-empty strings"):
        ecovil.run_scenario(SYNTHETIC, out_dir=tmp_path / "r", overrides={"": 1})


def test_two_threads_get_a_clear_error_not_a_crash(tmp_path):
    results = {}

    def first():
        try:
            results["first"] = ecovil.run_scenario(PEACHTREE, out_dir=tmp_path / "a", pandas=False)
        except BaseException as e:  # noqa: BLE001 (reported below)
            results["first"] = e

    t = threading.Thread(target=first)
    t.start()
    # Wait until the first run holds the process-wide slot (it holds it for its whole run).
    while not ecovil._ecovil._simulation_active() and t.is_alive():
        t.join(0.001)
    assert ecovil._ecovil._simulation_active(), "the first run ended before it was seen running"
    with pytest.raises(ecovil.SimulationActiveError,
                       match="another simulation is running in this process"):
        ecovil.run_scenario(SYNTHETIC, out_dir=tmp_path / "b")
    t.join()
    assert not isinstance(results["first"], BaseException), results["first"]
    assert results["first"]["summary"]["integrity"]["ok"]
    assert not (tmp_path / "b").exists()  # refused before anything was written
    # The slot is free again: a run after the first one works.
    assert not ecovil._ecovil._simulation_active()
    again = ecovil.run_scenario(SYNTHETIC, out_dir=tmp_path / "c", pandas=False,
                                overrides=["max_duration_s=10"])
    assert again["summary"]


def test_stubs_and_py_typed_are_next_to_the_module():
    assert os.path.exists(os.path.join(PKG, "py.typed"))
    with open(os.path.join(PKG, "__init__.pyi")) as f:
        stub = ast.parse(f.read())
    stub_funcs = {n.name: n for n in stub.body if isinstance(n, ast.FunctionDef)}
    stub_classes = {n.name: n for n in stub.body if isinstance(n, ast.ClassDef)}
    imported = {a.asname or a.name for n in stub.body if isinstance(n, ast.ImportFrom)
                for a in n.names}
    for name in ecovil.__all__:
        assert name in stub_funcs or name in imported or name in stub_classes, \
            f"__init__.pyi lacks {name}"
    for name, node in stub_funcs.items():
        real = inspect.signature(getattr(ecovil, name))
        stub_params = [a.arg for a in node.args.args]
        assert stub_params == list(real.parameters), f"{name}: stub {stub_params} vs {list(real.parameters)}"
    # Simulation: the constructor's parameters, and every public member in one of the two stubs.
    init = [n for n in stub_classes["Simulation"].body
            if isinstance(n, ast.FunctionDef) and n.name == "__init__"][0]
    real = inspect.signature(ecovil.Simulation.__init__)
    assert [a.arg for a in init.args.args] == list(real.parameters)
    with open(os.path.join(PKG, "_ecovil.pyi")) as f:
        native_tree = ast.parse(f.read())
    native_sim = [n for n in native_tree.body if isinstance(n, ast.ClassDef) and n.name == "Simulation"][0]
    stub_members = ({n.name for n in native_sim.body if isinstance(n, ast.FunctionDef)}
                    | {n.name for n in stub_classes["Simulation"].body
                       if isinstance(n, ast.FunctionDef)}
                    | {n.target.id for n in stub_classes["Simulation"].body
                       if isinstance(n, ast.AnnAssign)})
    public_members = {n for n in dir(ecovil.Simulation) if not n.startswith("_")}
    assert public_members <= stub_members, f"Simulation stub lacks {public_members - stub_members}"
    with open(os.path.join(PKG, "_ecovil.pyi")) as f:
        native = {n.name for n in ast.parse(f.read()).body
                  if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    public_native = {n for n in dir(ecovil._ecovil) if not n.startswith("__")}
    assert public_native <= native, f"_ecovil.pyi lacks {public_native - native}"


def test_help_covers_every_name():
    text = pydoc.render_doc(ecovil, renderer=pydoc.plaintext)
    public = {n for n in dir(ecovil) if not n.startswith("_")
              and not inspect.ismodule(getattr(ecovil, n))}
    assert public <= set(ecovil.__all__), f"public but not in __all__: {public - set(ecovil.__all__)}"
    for name in ecovil.__all__:
        obj = getattr(ecovil, name)
        assert name in text, f"help(ecovil) does not show {name}"
        assert inspect.getdoc(obj), f"{name} has no docstring"
        assert name in ecovil.__doc__, f"the module docstring does not list {name}"
    for member in (n for n in dir(ecovil.Simulation) if not n.startswith("_")):
        assert member in inspect.getdoc(ecovil.Simulation), f"help(Simulation) lacks {member}"
