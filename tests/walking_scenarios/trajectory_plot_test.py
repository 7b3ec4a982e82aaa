#!/usr/bin/python3
"""The picture of a corrected lockstep run (issue 8: "stride-plot draws planned, corrected and
ground-truth footsteps and path for a run").

    trajectory_plot_test.py BIN_DIR SCENARIO.yaml OUT_DIR

Runs `stride-sim scenario` on a short walk with drift and localization, checks the trace it
leaves beside the report against the scenario and itself (every planned step is there with the
scenario's pose; the steps the corrections moved are the ones whose played pose differs; every
step played has a true footprint; the true final base is near the plan, as the report says),
then has stride-plot draw it and checks the PNG: a PNG of the expected size with more than a
blank page in it.
"""
import csv
import math
import os
import struct
import subprocess
import sys

import yaml


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def main():
    bin_dir, scenario, out_dir = sys.argv[1:4]
    os.makedirs(out_dir, exist_ok=True)
    report = os.path.join(out_dir, "run.json")
    prefix = report[:-len(".json")]
    for suffix in (".footsteps.csv", ".corrections.csv", ".path.csv", ".png"):
        if os.path.exists(prefix + suffix):
            os.remove(prefix + suffix)
    subprocess.run([os.path.join(bin_dir, "stride-sim"), "scenario", scenario, "--report", report],
                   check=True)
    import json
    with open(report) as f:
        rep = json.load(f)
    scen = yaml.safe_load(open(scenario))
    plan = scen["walk"]["footsteps"]
    drift = scen.get("drift", {})
    reach_m = max(math.hypot(p["x"], p["y"]) for p in plan)
    max_drift_m = len(plan) * (math.hypot(*drift.get("per_step_m", [0.0, 0.0]))
                               + abs(drift.get("per_step_rad", 0.0)) * reach_m)

    steps = rows(prefix + ".footsteps.csv")
    decisions = rows(prefix + ".corrections.csv")
    path = rows(prefix + ".path.csv")
    planned = [r for r in steps if r["origin"] == "plan"]
    start = [r for r in steps if r["origin"] == "start"]
    played = [r for r in steps if r["origin"] != "start"]
    applied = [r for r in decisions if r["outcome"] == "applied"]
    print("trace: %d planned steps, %d played, %d decisions (%d applied), %d path samples"
          % (len(planned), len(played), len(decisions), len(applied), len(path)))

    if len(start) != 2:
        fail("expected the two start feet, got %d" % len(start))
    if len(planned) != len(plan):
        fail("%d planned steps in the trace, %d in the scenario" % (len(planned), len(plan)))
    for k, (r, p) in enumerate(zip(sorted(planned, key=lambda r: int(r["number"])), plan)):
        if int(r["number"]) != k or r["side"] != p["side"]:
            fail("planned step %d: number %s side %s, scenario side %s"
                 % (k, r["number"], r["side"], p["side"]))
        if math.hypot(float(r["planned_x_m"]) - p["x"], float(r["planned_y_m"]) - p["y"]) > 1e-4:
            fail("planned step %d at (%s, %s), scenario (%g, %g)"
                 % (k, r["planned_x_m"], r["planned_y_m"], p["x"], p["y"]))
    if not applied:
        fail("no correction applied: nothing for the picture to show")
    corrected = [r for r in played if r["corrected"] == "1"]
    if not corrected:
        fail("corrections were applied but no step's played pose differs from its plan")
    for r in played:
        d = math.hypot(float(r["played_x_m"]) - float(r["planned_x_m"]),
                       float(r["played_y_m"]) - float(r["planned_y_m"]))
        dyaw = abs(float(r["played_yaw_rad"]) - float(r["planned_yaw_rad"]))
        if (r["corrected"] == "1") != (d > 1e-5 or dyaw > 1e-5):
            fail("step %s: corrected=%s but moved %.6f m / %.6f rad" % (r["number"],
                                                                        r["corrected"], d, dyaw))
        # A step never moves more than the odometry drift of the walk (the scenario's): per step
        # its translation, plus its yaw turning the estimate about the start, over the plan's
        # reach (one correction is bounded per two steps, 0.05 m forward, 0.04 m lateral).
        if d > max_drift_m + 0.05:
            fail("step %s moved %.3f m from its plan (drift bound %.3f m)"
                 % (r["number"], d, max_drift_m + 0.05))
    landed = [r for r in played if r["landed_t_s"]]
    if len(landed) < len(plan):
        fail("%d steps landed, %d planned" % (len(landed), len(plan)))
    for r in landed:
        if not r["true_x_m"]:
            fail("step %s landed without a true footprint" % r["number"])
    # The true footprints follow the original plan (the drift is corrected): the last planned
    # step within a few cm of its plan.
    last = max(planned, key=lambda r: int(r["number"]))
    miss = math.hypot(float(last["true_x_m"]) - float(last["planned_x_m"]),
                      float(last["true_y_m"]) - float(last["planned_y_m"]))
    print("last planned step: true footprint %.4f m from its plan" % miss)
    if miss > 0.05:
        fail("the last step landed %.3f m from its plan" % miss)
    # The path's true base ends where the report says.
    end = path[-1]
    if math.hypot(float(end["base_true_x_m"]) - rep["final_base"]["x"],
                  float(end["base_true_y_m"]) - rep["final_base"]["y"]) > 0.01:
        fail("the path's last true base is not the report's final base")
    print("report: final error %.4f m, %.4f rad" % (rep["final_error_m"],
                                                   rep["final_yaw_error_rad"]))

    subprocess.run(["/usr/bin/python3", os.path.join(bin_dir, "stride-plot"), report], check=True)
    png = prefix + ".png"
    if not os.path.exists(png):
        fail("stride-plot wrote no %s" % png)
    size = os.path.getsize(png)
    with open(png, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        fail("%s is not a PNG" % png)
    w, h = struct.unpack(">II", head[16:24])
    print("picture: %s, %d x %d px, %d bytes" % (png, w, h, size))
    if w < 600 or h < 400 or size < 20000:
        fail("the picture is too small to hold the drawing")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    img = mpimg.imread(png)
    rgb = img[:, :, :3]
    # Non-trivial: a good share of the pixels is not background, and there is colour in it
    # (the orange corrected steps, the coloured footprints).
    ink = (rgb.sum(axis=2) < 2.9).mean()
    colour = ((rgb.max(axis=2) - rgb.min(axis=2)) > 0.2).mean()
    print("picture: %.1f %% ink, %.2f %% coloured" % (100 * ink, 100 * colour))
    if ink < 0.03 or colour < 0.002:
        fail("the picture is nearly blank")
    print("OK")


if __name__ == "__main__":
    main()
