#!/usr/bin/env python3
"""`ecovil serve --gui` under Xvfb with the stand-in car on loopback DDS (its own domain id): a
screenshot of the live view shows the ego (red, tracked), the human drivers (blue) and a hosted CAV
(green); without a display it is a clear error; the session ends cleanly (exit 0) and its recording is complete (header, ticks, the closing
summary line), as are SUMO's tripinfo and FCD.

usage: serve_view_test.py ECOVIL STANDIN SCENARIO LOOPBACK_XML XVFB
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np

from live_view_test import COLORS, check_screenshot, start_xvfb

DOMAIN = 213  # no other test uses it (tests/vil, tests/bridge: 150..212, 220; tests/app: 214)
DURATION_S = 16


def standin_start(sc_text):
    """The car's start in its track frame (tests/vil/vil_test_util.h StandinStartArgs)."""
    import yaml
    sc = yaml.safe_load(sc_text)
    x = sc["start_signal"]["position_m"] - 5.0 - sc["traffic"]["virtual_vehicles"] * sc["traffic"]["queue_spacing_m"]
    y = -1.6  # vil/frame.h kLaneCentreY_m
    v = sc["vil"]
    rot = math.radians(v["track_rotation_deg"])
    dx, dy = x - v["track_offset_x_m"], y - v["track_offset_y_m"]
    tx, ty = math.cos(rot) * dx + math.sin(rot) * dy, -math.sin(rot) * dx + math.cos(rot) * dy
    heading = (90.0 + v["track_rotation_deg"]) % 360.0
    return ["--origin-x-m", repr(tx), "--origin-y-m", repr(ty), "--heading-deg", repr(heading)]


def main():
    ecovil, standin, scenario, loopback, xvfb = sys.argv[1:6]
    tmp = tempfile.mkdtemp(prefix="ecovil_serve_gui_test_")
    with open(scenario) as f:
        text = f.read()
    assert "automated_ids: []" in text
    text = text.replace("automated_ids: []", "automated_ids: [2]")  # one hosted CAV in the view
    sc_path = os.path.join(tmp, "scenario.yaml")
    with open(sc_path, "w") as f:
        f.write(text)
    out = os.path.join(tmp, "live")
    shot = os.path.join(tmp, "shot.png")
    # Without a display: a clear error, not SUMO's crash inside FOX.
    no_display = {k: v for k, v in os.environ.items() if k != "DISPLAY"}
    r = subprocess.run([ecovil, "serve", sc_path, "--domain", str(DOMAIN), "--duration-s", "1", "--out",
                        os.path.join(tmp, "nodisplay"), "--no-plot", "--gui"],
                       env=dict(no_display, CYCLONEDDS_URI="file://" + loopback), capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 1 and "needs a display" in r.stderr, f"without a display: {r.returncode} {r.stderr}"
    xv, display = start_xvfb(xvfb)
    env = dict(os.environ, DISPLAY=display, CYCLONEDDS_URI="file://" + loopback)
    try:
        server = subprocess.Popen([ecovil, "serve", sc_path, "--rate", "10", "--domain", str(DOMAIN),
                                   "--ego-controller", "cav", "--duration-s", str(DURATION_S), "--out", out,
                                   "--no-plot", "--no-status-line", "--gui", "--gui-screenshot", shot,
                                   "--gui-screenshot-at", "12"],
                                  env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        time.sleep(1.5)  # SUMO start-up; the ego waits at its start meanwhile
        car = subprocess.Popen([standin, "--domain-id", str(DOMAIN), "--rate-hz", "10", "--duration-s",
                                str(DURATION_S + 4)] + standin_start(text),
                               env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            log, _ = server.communicate(timeout=60)
        finally:
            car.terminate()
            car.wait(timeout=10)
        print(log)
        assert server.returncode == 0, f"ecovil serve --gui exited {server.returncode}"
        img = check_screenshot(shot, COLORS)
        h, w = img.shape[:2]
        # Tracked: the ego is drawn near the centre of the view (trackVehicle keeps it there).
        ego = np.all(np.abs(img[..., :3].astype(int) - np.array(COLORS["ego"])) <= 12, axis=-1)
        cx = float(np.mean(np.nonzero(ego)[1]))
        assert abs(cx - w / 2) < 0.25 * w, f"ego at x = {cx:.0f} px, not near the view's centre ({w / 2:.0f})"
        # The recording is complete: header, one line per tick, the closing summary (Z) line.
        with open(os.path.join(out, "session.vilrec")) as f:
            lines = f.read().splitlines()
        assert lines and lines[-1].startswith("Z"), "the recording has no closing summary line"
        summary = json.loads(lines[-1][1:].strip())
        assert summary["ticks"] >= DURATION_S * 10 - 2, summary["ticks"]
        with open(os.path.join(out, "session.json")) as f:
            json.load(f)
        with open(os.path.join(out, "tripinfo.xml")) as f:
            assert f.read().rstrip().endswith("</tripinfos>"), "tripinfo.xml not closed"
        with open(os.path.join(out, "fcd.xml")) as f:
            assert f.read().rstrip().endswith("</fcd-export>"), "fcd.xml not closed"
        print(f"ticks {summary['ticks']}, compute p50 {summary['compute']['p50_us'] / 1e3:.2f} ms, "
              f"p99 {summary['compute']['p99_us'] / 1e3:.2f} ms, overruns {summary['overruns']}")
        if os.environ.get("ECOVIL_KEEP_SHOT"):
            shutil.copyfile(shot, os.environ["ECOVIL_KEEP_SHOT"])
    finally:
        xv.terminate()
        xv.wait(timeout=10)
    shutil.rmtree(tmp)
    print("ok")


if __name__ == "__main__":
    main()
