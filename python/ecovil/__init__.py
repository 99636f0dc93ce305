"""ecovil from Python: plan a trajectory, run a scenario, load run and sweep directories.

Names: plan, run_scenario, Simulation, load_run, load_sweep, read_table, version, data_dir,
ConfigError, SimulationActiveError (help(ecovil.<name>) for each).

    import ecovil
    p = ecovil.plan(signals=[dict(position_m=300, cycle_s=90, green_onset_s=57, green_s=46,
                                  amber_s=5)], state=dict(t_s=0, s_m=0, v_mps=10), stop_sign_m=600)
    run = ecovil.run_scenario("scenarios/synthetic.yaml", out_dir="runs/py", ego_controller="cav")
    runs = ecovil.load_sweep("runs/matrix-smoke")["runs"]
    with ecovil.Simulation("scenarios/peachtree.yaml", out_dir="runs/py-ego",
                           ego_controller="python") as sim:
        sim.set_ego_controller(lambda view: 0.5 if view["ego"]["speed_mps"] < 10 else 0.0)
        while sim.step():
            pass
    run = sim.result  # what load_run returns

Tables (trajectories.csv, runs.csv, vehicles.csv) come back as pandas DataFrames when pandas is
installed, otherwise as plain dicts of column name -> list (numbers converted, empty cells None);
`table["speed_mps"]` works with both. Pass pandas=False (or True) to choose. A run's trajectories
without pandas are a dict of column name -> numpy array (numbers as float64 or int64, empty cells
NaN; text columns as str arrays), and plan()'s sampled trajectory is numpy arrays too.

Errors: a bad value of a keyword raises ValueError naming it; a bad scenario file (or --set
override) raises ecovil.ConfigError, a subclass of RuntimeError, "<file>: <key>: <problem>".

One simulation per process: SUMO (libsumo) runs one simulation per process. While one runs (a
run_scenario call in another thread, or a Simulation not yet finished), a second raises
ecovil.SimulationActiveError (a subclass of RuntimeError) instead of crashing the interpreter;
run parallel simulations in separate processes (multiprocessing, or `ecovil sweep --jobs N`).
"""

import csv
import json
import os

import numpy as _np

from ._ecovil import ConfigError, SimulationActiveError, data_dir, version  # noqa: F401
from ._ecovil import Simulation as _Simulation
from ._ecovil import plan as _plan
from ._ecovil import run_scenario as _run_scenario

__all__ = ["plan", "run_scenario", "Simulation", "load_run", "load_sweep", "read_table", "version",
           "data_dir", "ConfigError", "SimulationActiveError"]
__version__ = version().split(" ")[0]


def plan(signals, state, tuning=None, stop_sign_m=-1.0, leader=None, sample_s=0.0):
    """One step of the CAV eco-speed planner (PLANNER.md).

    signals: list of dicts, each {position_m, cycle_s, green_onset_s, green_s, amber_s} (fixed-time
        programme, absolute seconds) or {position_m, windows: [(start_s, end_s), ...]}.
    state: {t_s, s_m, v_mps}.  tuning: PlannerOptions fields, e.g. {r_des, dt_des_s, dt_fea_s,
        v2i_range_m, speed_limit_mps}.  stop_sign_m < 0: none.  leader: {position_m, speed_mps,
        accel_mps2} or None.  sample_s > 0 adds the sampled trajectory.
    Returns a dict: status, usable, source, position_m, t_enter_s, v_enter_mps (signals then the
    end point), green_windows_s, a_ff_mps2, a_cf_mps2, a_ref_mps2, v_ref_mps, cost[, trajectory:
    {t_s, s_m, v_mps, a_mps2} as numpy float64 arrays]. Unknown keys or bad values raise ValueError.
    """
    p = _plan(list(signals), dict(state), dict(tuning or {}), float(stop_sign_m),
              None if leader is None else dict(leader), float(sample_s))
    if "trajectory" in p:
        p["trajectory"] = {k: _np.asarray(v, dtype=float) for k, v in p["trajectory"].items()}
    return p


def _override_list(overrides):
    """overrides as the --set list: a dict {key: value} or a list of "key=value" strings."""
    if isinstance(overrides, str):
        return [overrides]
    if isinstance(overrides, dict):
        out = []
        for key, value in overrides.items():
            if not isinstance(key, str) or not key:
                raise ValueError(f"overrides: keys must be non-empty strings, got {key!r}")
            if isinstance(value, bool):
                value = "true" if value else "false"
            elif isinstance(value, (list, tuple)):
                value = "[" + ", ".join(str(v) for v in value) + "]"
            out.append(f"{key}={value}")
        return out
    return [str(o) for o in overrides]


def run_scenario(scenario_file, out_dir="", seed=None, ego_controller=None, v2i_range_m=None,
                 automated_ids=None, plot=False, pandas=None, no_automated=False, overrides=(),
                 automated_controller=None):
    """Runs a scenario headless through SUMO (like `ecovil run`) and returns load_run(run_dir).

    The overrides are those of `ecovil run`, checked by the same function: seed (--seed),
    ego_controller, v2i_range_m (--v2i-range), automated_ids, no_automated and overrides, the
    scenario keys of --set as a dict {"controllers.av.time_headway_s": 0} or a list of "key=value"
    strings. automated_controller (auto | av | cav | cav-q | cav-fuel | glosa) is what the automated_ids
    vehicles run (the key traffic.automated_controller). A bad value of a keyword raises
    ValueError naming it; a bad scenario file or override ecovil.ConfigError (a RuntimeError)
    "<file>: <key>: <problem>". While another simulation runs in this process (another thread):
    ecovil.SimulationActiveError.
    """
    r = _run_scenario(os.fspath(scenario_file), os.fspath(out_dir), seed, ego_controller,
                      v2i_range_m, None if automated_ids is None else list(automated_ids), plot,
                      bool(no_automated), _override_list(overrides),
                      None if automated_controller is None else str(automated_controller))
    return load_run(r["run_dir"], pandas=pandas)


class Simulation(_Simulation):
    """One corridor run stepped from Python, through the harness of `ecovil run` (same set-up,
    same outputs, same integrity checks): docs/python.md.

        Simulation(scenario_file, out_dir="", seed=None, ego_controller=None, v2i_range_m=None,
                   automated_ids=None, plot=False, no_automated=False, overrides=(),
                   automated_controller=None, pandas=None)

    The keywords are those of run_scenario. ego_controller="python": the ego is driven from
    Python (set_ego_accel(a_mps2), or set_ego_controller(controller) with controller(view) ->
    a_mps2 called every step; view = {t_s, step_s, ego, leader, signals, speed_limit_mps,
    stop_sign_m}); the run's ego kind reads hv and config.json's command_line ends with
    "ego_controller=python". SUMO applies the command as setSpeed(max(0, v + a * step_s)) with
    no safety checks: the controller must stop for red lights and leaders itself.

    step() advances one step and returns False once the run is over (every vehicle arrived or
    max_duration_s); run() steps to the end and finishes. vehicles(), ego() (dicts: id, kind,
    present, arrived, s_m, x_m, y_m, speed_mps, accel_mps2, leader_id, gap_m) and spat() (per
    signal: id, position_m, state, next_change_s, next_change_max_s, actuated, cycle_s, windows
    [(start_s, end_s), ...]) read the current step; time_s, step_s, done, run_dir, python_ego
    (ego_controller="python"). finish()
    ends the run, commits its outputs (summary.json last) and returns load_run(run_dir), also
    kept as .result; leaving a `with` block finishes the run. Until then the process holds its
    one simulation: another raises SimulationActiveError. An exception in the controller is
    raised by the step() that called it (the ego brakes that step).
    """

    def __init__(self, scenario_file, out_dir="", seed=None, ego_controller=None, v2i_range_m=None,
                 automated_ids=None, plot=False, no_automated=False, overrides=(),
                 automated_controller=None, pandas=None):
        super().__init__(os.fspath(scenario_file), os.fspath(out_dir), seed, ego_controller,
                         v2i_range_m, None if automated_ids is None else list(automated_ids),
                         plot, bool(no_automated), _override_list(overrides),
                         None if automated_controller is None else str(automated_controller))
        self._pandas = pandas
        self.result = None

    def finish(self):
        """Ends the run (SUMO closed, outputs committed) and returns load_run(run_dir)."""
        if self.result is None:
            r = super().finish()
            self.result = load_run(r["run_dir"], pandas=self._pandas)
        return self.result

    def run(self):
        """Steps until the run is over, then finish()."""
        while self.step():
            pass
        return self.finish()

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        if self.result is None:
            if exc_type is None:
                self.finish()
            else:
                super().finish()  # end the run and free the process's simulation; re-raise exc
        return False


def _want_pandas(pandas):
    if pandas is False:
        return None
    try:
        import pandas as pd
    except ImportError:
        if pandas:
            raise
        return None
    return pd


def _number(text):
    if text == "":
        return None
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _as_array(values):
    """A column as a numpy array: int64 if every cell is an int, float64 (empty cells NaN) if every
    cell is a number or empty, otherwise str."""
    if all(isinstance(v, int) for v in values):
        return _np.asarray(values, dtype=_np.int64)
    if all(v is None or isinstance(v, (int, float)) for v in values):
        return _np.asarray([_np.nan if v is None else v for v in values], dtype=float)
    return _np.asarray(["" if v is None else str(v) for v in values], dtype=str)


def read_table(path, pandas=None, numpy=False):
    """A CSV file as a DataFrame (pandas) or a dict of column name -> list (numpy=True: of numpy
    arrays, see the module's help)."""
    pd = _want_pandas(pandas)
    if pd is not None:
        return pd.read_csv(path)
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        columns = {name: [] for name in header}
        for row in reader:
            if len(row) != len(header):
                raise ValueError(f"{path}: row with {len(row)} cells, header has {len(header)}")
            for name, cell in zip(header, row):
                columns[name].append(_number(cell))
    if numpy:
        return {name: _as_array(values) for name, values in columns.items()}
    return columns


def _json(path):
    with open(path) as f:
        return json.load(f)


def load_run(run_dir, pandas=None):
    """A run directory (`ecovil run` / a sweep's runs/<id>): summary, config, run_info, trajectories
    (a DataFrame, or without pandas a dict of column name -> numpy array)."""
    run_dir = os.fspath(run_dir)
    summary = os.path.join(run_dir, "summary.json")
    if not os.path.exists(summary):
        raise FileNotFoundError(f"{run_dir}: not a complete run directory (no summary.json)")
    out = {"run_dir": run_dir, "summary": _json(summary)}
    for name in ("config", "run_info"):
        p = os.path.join(run_dir, name + ".json")
        out[name] = _json(p) if os.path.exists(p) else None
    traj = os.path.join(run_dir, "trajectories.csv")
    out["trajectories"] = read_table(traj, pandas, numpy=True) if os.path.exists(traj) else None
    return out


def load_sweep(sweep_dir, pandas=None, runs=False):
    """A sweep directory: runs.csv, vehicles.csv, sweep.json; runs=True also loads every run."""
    sweep_dir = os.fspath(sweep_dir)
    runs_csv = os.path.join(sweep_dir, "runs.csv")
    if not os.path.exists(runs_csv):
        raise FileNotFoundError(f"{sweep_dir}: not a sweep directory (no runs.csv)")
    out = {
        "sweep_dir": sweep_dir,
        "runs": read_table(runs_csv, pandas),
        "vehicles": read_table(os.path.join(sweep_dir, "vehicles.csv"), pandas),
        "sweep": _json(os.path.join(sweep_dir, "sweep.json")),
    }
    if runs:
        base = os.path.join(sweep_dir, "runs")
        out["run_dirs"] = {name: load_run(os.path.join(base, name), pandas)
                           for name in sorted(os.listdir(base))
                           if os.path.exists(os.path.join(base, name, "summary.json"))}
    return out
