"""tools/report.py (issue 23): the study's table (fuel saving by V2I range x penetration) recomputed from
runs.csv, one uncertainty convention (every whisker and band a 95 % t interval), no empty sections, and the
integrity line of a smoke-like matrix (HV and CAV ego only, all-human traffic)."""
import json
import math
import os
import subprocess
import sys

import matplotlib.axes
import numpy as np
import pytest
from scipy import stats as sps

sys.path.insert(0, os.path.dirname(__file__))
import test_report as fx  # noqa: E402  (the fixture sweep and its helpers)

report = fx.report


def run_report(d):
    out = subprocess.run([sys.executable, os.path.join(fx.TOOLS, "report.py"), d], capture_output=True, text=True,
                         timeout=100)
    assert out.returncode == 0, out.stderr
    return open(os.path.join(d, "report", "report.md")).read()


def t_interval(xs):
    xs = np.array(xs, dtype=float)
    half = sps.t.ppf(0.975, xs.size - 1) * xs.std(ddof=1) / math.sqrt(xs.size)
    return xs.mean(), xs.mean() - half, xs.mean() + half


def with_penetration(d):
    """The fixture plus the matrix's penetration axis: a level pen0.3 (ids 2, 5, 9, 12 of 13) with the HV ego at
    300 m, and runs.csv's automated_share column as the sweep writes it."""
    def edit(rows):
        extra = []
        for r in rows:
            r["automated_share"] = "0.07692" if r["traffic"] == "partial" else "0"
            if r["traffic"] == "partial":
                p = dict(r)
                p["traffic"] = "pen0.3"
                p["automated_ids"] = "2 5 9 12"
                p["automated_share"] = "0.3"
                p["run_id"] = r["run_id"].replace("_partial_", "_pen0.3_")
                p["ego_fuel_midsuv_g"] = str(float(r["ego_fuel_midsuv_g"]) * 0.9)
                extra.append(p)
        return rows + extra
    fx.rewrite_runs(d, edit)
    meta = json.load(open(os.path.join(d, "sweep.json")))
    meta["matrix"]["traffic"].append({"name": "pen0.3", "automated_ids": [2, 5, 9, 12], "automated_share": "0.3"})
    json.dump(meta, open(os.path.join(d, "sweep.json"), "w"))
    return d


def test_a_study_table_cell_is_the_paired_saving_recomputed_from_runs_csv(tmp_path):
    d = with_penetration(fx.write_fixture(str(tmp_path / "sweep")))
    md = run_report(d)
    runs = report.read_csv(os.path.join(d, "runs.csv"))

    def ego(traffic, ego_kind, rng, field):
        return {int(r["seed"]): float(r[field]) for r in runs
                if (r["traffic"], r["ego_controller"], r["v2i_range_m"]) == (traffic, ego_kind, rng)}

    table = os.path.join(d, "report", "study_table.csv")
    for traffic, ego_kind, rng in [("pen0.3", "hv", "300"), ("none", "cav", "300")]:
        for model in ("midsuv", "sumo"):
            base, x = ego("none", "hv", "n/a", f"ego_fuel_{model}_g"), ego(traffic, ego_kind, rng, f"ego_fuel_{model}_g")
            mean, lo, hi = t_interval([100 * (base[s] - x[s]) / base[s] for s in sorted(base)])
            cell = fx.row(table, route="r1", ego_controller=ego_kind, traffic=traffic, v2i_range_m=rng)
            assert cell["n_seeds"] == "3"
            assert float(cell[f"fuel_saving_{model}_pct_mean"]) == pytest.approx(mean, abs=1e-3)
            assert float(cell[f"fuel_saving_{model}_pct_ci_lo"]) == pytest.approx(lo, abs=1e-3)
            assert float(cell[f"fuel_saving_{model}_pct_ci_hi"]) == pytest.approx(hi, abs=1e-3)
        base, x = ego("none", "hv", "n/a", "ego_travel_time_s"), ego(traffic, ego_kind, rng, "ego_travel_time_s")
        assert float(cell["travel_time_change_s_mean"]) == pytest.approx(np.mean([x[s] - base[s] for s in base]))
    pen = fx.row(table, route="r1", ego_controller="hv", traffic="pen0.3")
    assert float(pen["penetration"]) == pytest.approx(0.3)
    # In report.md: one table per route and ego kind, rows by penetration then range, the cell as mean [CI].
    section = md[md.index("## The study's table"):]
    section = section[:section.index("\n## ")]
    assert "### r1, HV ego" in section and "### r1, CAV ego" in section
    hv_rows = [line for line in section[section.index("### r1, HV ego"):].splitlines() if line.startswith("| 7.69 %")
               or line.startswith("| 30 %")]
    assert [r.split("|")[1].strip() for r in hv_rows] == ["7.69 % (partial)", "30 % (pen0.3)"]
    mean, lo, hi = t_interval([100 * (b - x) / b for b, x in zip(
        [100.0, 110.0, 90.0], [95.0 * 0.9, 104.5 * 0.9, 85.5 * 0.9])])
    assert f"{mean:.1f} [{lo:.1f}, {hi:.1f}]" in hv_rows[1]
    assert "95 % t interval" in section


def test_every_whisker_and_band_is_the_95_percent_t_interval(tmp_path, monkeypatch):
    seen = {"bar": [], "band": []}
    real_bar, real_fill = matplotlib.axes.Axes.bar, matplotlib.axes.Axes.fill_between

    def bar(self, x, height, *a, yerr=None, **k):
        if yerr is not None:
            seen["bar"].append((list(np.atleast_1d(height)), list(np.atleast_1d(yerr))))
        return real_bar(self, x, height, *a, yerr=yerr, **k)

    def fill(self, x, lo, hi, *a, **k):
        seen["band"].append((list(lo), list(hi)))
        return real_fill(self, x, lo, hi, *a, **k)

    monkeypatch.setattr(matplotlib.axes.Axes, "bar", bar)
    monkeypatch.setattr(matplotlib.axes.Axes, "fill_between", fill)
    d = fx.write_fixture(str(tmp_path / "sweep"))
    monkeypatch.setattr(sys, "argv", ["report.py", d])
    assert report.main() == 0
    savings = fx.row(os.path.join(d, "report", "savings_vs_hv_baseline.csv"), traffic="none", ego_controller="av")
    half = float(savings["fuel_saving_midsuv_pct_ci_hi"]) - float(savings["fuel_saving_midsuv_pct_mean"])
    std = float(savings["fuel_saving_midsuv_pct_std"])
    whiskers = [e for _, errs in seen["bar"] for e in errs]
    assert any(e == pytest.approx(half, abs=1e-3) for e in whiskers)
    assert not any(e == pytest.approx(std, abs=1e-6) for e in whiskers if std > 0)
    cav_av = fx.row(os.path.join(d, "report", "cav_vs_av.csv"), traffic="none", v2i_range_m="300")
    lo, hi = seen["band"][0][0][0], seen["band"][0][1][0]
    assert lo == pytest.approx(float(cav_av["fuel_saving_midsuv_pct_ci_lo"]), abs=1e-3)
    assert hi == pytest.approx(float(cav_av["fuel_saving_midsuv_pct_ci_hi"]), abs=1e-3)
    md = open(os.path.join(d, "report", "report.md")).read()
    assert "std over seeds" not in md and "min..max" not in md
    src = open(os.path.join(fx.TOOLS, "report.py")).read()
    assert "min..max" not in src and 'whiskers = std' not in src


def smoke_like(d):
    """The smoke matrix's shape: all-human traffic, HV and CAV ego only (no AV ego, no automated traffic)."""
    fx.write_fixture(d)
    fx.rewrite_runs(d, lambda rows: [r for r in rows if r["ego_controller"] != "av" and r["traffic"] == "none"])
    meta = json.load(open(os.path.join(d, "sweep.json")))
    meta["matrix"]["traffic"] = [{"name": "none", "automated_ids": []}]
    meta["matrix"]["ego_controllers"] = ["hv", "cav"]
    json.dump(meta, open(os.path.join(d, "sweep.json"), "w"))
    return d


def test_a_smoke_like_report_has_no_empty_section_and_a_right_integrity_line(tmp_path):
    md = run_report(smoke_like(str(tmp_path / "sweep")))
    assert "All 6 runs pass." in md
    assert "no seed with both runs ok" not in md  # no AV ego ran: nothing to pair, not an integrity problem
    assert "## CAV relative to AV ego" not in md
    assert "Left out, without data in this matrix:" in md and "needs both an AV and a CAV ego" in md
    lines = md.splitlines()
    for i, line in enumerate(lines):
        if line.startswith("#"):
            rest = lines[i + 1:]
            body = rest[:next((k for k, x in enumerate(rest) if x.startswith("#")), len(rest))]
            assert any(x.strip() for x in body), f"empty section {line!r}"
        if line.startswith("|---"):
            assert i + 1 < len(lines) and lines[i + 1].startswith("|"), f"table without rows after {lines[i - 1]!r}"


def test_every_report_figure_is_written_as_png_and_svg(tmp_path):
    d = with_penetration(fx.write_fixture(str(tmp_path / "sweep")))
    run_report(d)
    rep = os.path.join(d, "report")
    own = [f for f in os.listdir(rep) if f.endswith(".png")]  # the report's charts (copied diagrams live in folders)
    assert len(own) >= 3, own
    for png in own:
        assert os.path.exists(os.path.join(rep, png[:-4] + ".svg")), f"{png} has no SVG beside it"
