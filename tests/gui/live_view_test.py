#!/usr/bin/env python3
"""`ecovil run --gui` under Xvfb: a screenshot of the live view shows the vehicles in their kind
colours (ego red, HV blue, CAV green), and the GUI run writes the same trajectories, tripinfo and FCD as a
headless run of the same scenario (the view changes no behaviour; the outputs are complete).

usage: live_view_test.py ECOVIL SCENARIO XVFB
"""
import os
import shutil
import subprocess
import sys
import tempfile

import matplotlib.image as mpimg
import numpy as np

# src/sim/network.cpp VehicleColor
COLORS = {"ego": (228, 26, 28), "hv": (0, 114, 178), "cav": (0, 158, 115)}
MIN_PIXELS = 15  # a vehicle at the view's scale covers about 100 pixels


def start_xvfb(xvfb):
    r, w = os.pipe()
    proc = subprocess.Popen([xvfb, "-displayfd", str(w), "-screen", "0", "1280x800x24", "-nolisten", "tcp"],
                            pass_fds=(w,), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(w)
    with os.fdopen(r) as f:
        display = f.readline().strip()
    if not display:
        proc.kill()
        raise SystemExit("Xvfb did not report a display")
    return proc, ":" + display


def count_colour(img, rgb, tol=12):
    px = img[..., :3].astype(int)
    return int(np.sum(np.all(np.abs(px - np.array(rgb)) <= tol, axis=-1)))


def check_screenshot(shot, colors, min_pixels=MIN_PIXELS):
    """Reads the screenshot as uint8 RGB(A), checks its size and that every kind colour covers at least
    min_pixels pixels; returns the image."""
    assert os.path.exists(shot), "no screenshot written"
    img = mpimg.imread(shot)
    if img.dtype != np.uint8:
        img = (img * 255).round().astype(np.uint8)
    h, w = img.shape[:2]
    assert w >= 800 and h >= 400, f"screenshot is only {w}x{h}"
    counts = {k: count_colour(img, c) for k, c in colors.items()}
    print(f"screenshot {w}x{h}, pixels of each kind colour: {counts}")
    for kind, n in counts.items():
        assert n >= min_pixels, f"{kind} colour {colors[kind]} not visible in the screenshot ({n} pixels)"
    return img


def body(path):
    with open(path) as f:
        text = f.read()
    return text[text.find("-->"):]


def main():
    ecovil, scenario, xvfb = sys.argv[1:4]
    tmp = tempfile.mkdtemp(prefix="ecovil_gui_test_")
    common = [ecovil, "run", scenario, "--no-plot", "--quiet", "--ego-controller", "cav", "--automated-ids", "12"]
    xv, display = start_xvfb(xvfb)
    try:
        shot = os.path.join(tmp, "shot.png")
        env = dict(os.environ, DISPLAY=display)
        gui = subprocess.run(common + ["--out", os.path.join(tmp, "gui"), "--gui", "--gui-delay-ms", "0",
                                       "--gui-screenshot", shot, "--gui-screenshot-at", "60"],
                             env=env, capture_output=True, text=True, timeout=90)
        assert gui.returncode == 0, f"ecovil run --gui failed ({gui.returncode}):\n{gui.stdout}\n{gui.stderr}"
        check_screenshot(shot, COLORS)
        # The live view changes nothing: same trajectories as headless.
        headless = subprocess.run(common + ["--out", os.path.join(tmp, "headless")], capture_output=True, text=True,
                                  timeout=60)
        assert headless.returncode == 0, headless.stderr
        with open(os.path.join(tmp, "gui", "trajectories.csv"), "rb") as a, \
                open(os.path.join(tmp, "headless", "trajectories.csv"), "rb") as b:
            assert a.read() == b.read(), "GUI run's trajectories differ from the headless run's"
        # SUMO's own outputs are complete and equal too (their opening comment masked).
        for name in ("tripinfo.xml", "fcd.xml"):
            a, b = (body(os.path.join(tmp, d, name)) for d in ("gui", "headless"))
            assert len(a) > 1000 and a == b, f"GUI run's {name} differs from the headless run's"
    finally:
        xv.terminate()
        xv.wait(timeout=10)
    shutil.rmtree(tmp)
    print("ok")


if __name__ == "__main__":
    main()
