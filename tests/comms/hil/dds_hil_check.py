#!/usr/bin/python3
"""Judges a DDS demo run (dds_hil_test.sh): OUT holds hil_run.sh's artifacts, the drill's log and
the recording (OUT/recording, stride-record).

    dds_hil_check.py OUT ROBOT_CONFIG

Checks, each printed with its numbers:
  1. the footstep plan and the e-stop sent over DDS were accepted (the drill's stride-cmd);
  2. the robot walked: the simulator's pelvis went forward >= 0.35 m (the plan: 0.5 m) and the
     feet touched down >= 6 times after the plan was sent;
  3. localization estimates arrived over DDS: stride-sim published them, the listener's verdicts
     for them are in the recording (>= 20);
  4. the e-stop damped the robot: the supervisor's telemetry went to FAULT with issue ESTOP, the
     faults topic says estop, and the joints' setpoints after it have kp = 0 and kd > 0;
  5. the recording lost nothing: no sequence gap on any topic, and the firmware published every
     snapshot its loop handed to the telemetry bridge (firmware.json "dds");
  6. the SIGTERM at the end shut the firmware down cleanly: exit reason SIGTERM, final state off,
     every simulated drive heard "exit motor mode" and ended out of motor mode, and (when the bus
     capture is complete) the candump log has exit motor mode on every drive after the signal.
Exit status 0 when all hold.
"""
import csv
import json
import os
import re
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "hil"))
import hil_check  # noqa: E402  (the candump reader, its drop lines and the config's joint map)


def rows(path):
    if not os.path.exists(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def f(r, k, d=float("nan")):
    try:
        return float(r.get(k))
    except (TypeError, ValueError):
        return d


def main():
    out = sys.argv[1]
    config = sys.argv[2]
    rec = os.path.join(out, "recording")
    ok = True

    def check(cond, what):
        nonlocal ok
        print("%s %s" % ("ok  " if cond else "FAIL", what))
        ok = ok and cond

    drill = open(os.path.join(out, "drill.log")).read() if os.path.exists(
        os.path.join(out, "drill.log")) else ""
    check("accepted: footsteps" in drill, "footstep plan over DDS accepted")
    check("accepted: estop" in drill, "e-stop over DDS accepted")

    # The robot's time of the e-stop: the supervisor's first FAULT sample in the recording.
    sup = rows(os.path.join(rec, "supervisor.csv"))
    estop = [r for r in sup if r.get("state") == "6" and r.get("active_issue") == "1"]
    check(bool(estop), "supervisor telemetry: FAULT with issue ESTOP (%d samples)" % len(estop))
    t_estop = f(estop[0], "stamp_ns") * 1e-9 if estop else float("inf")

    gt = rows(os.path.join(out, "ground_truth.csv"))
    xs = [f(r, "base_x_m") for r in gt]
    walked = max(xs) - xs[0] if xs else 0.0
    check(walked >= 0.35, "pelvis went forward %.3f m (>= 0.35; plan 0.5)" % walked)
    touchdowns = 0
    for side in ("l", "r"):
        prev = None
        for r in gt:
            c = r.get(side + "_contact") == "1"
            if prev is False and c:
                touchdowns += 1
            prev = c
    check(touchdowns >= 6, "%d touchdowns in the simulator (>= 6)" % touchdowns)

    sim_log = open(os.path.join(out, "sim.log")).read() if os.path.exists(
        os.path.join(out, "sim.log")) else ""
    m = re.search(r"(\d+) localization estimates published", sim_log)
    published = int(m.group(1)) if m else 0
    results = rows(os.path.join(rec, "command_results.csv"))
    loc = [r for r in results if r.get("command") == "5"]
    loc_ok = [r for r in loc if r.get("accepted") == "1"]
    check(published >= 20, "stride-sim published %d localization estimates" % published)
    check(len(loc) >= 20, "%d localization verdicts from the robot's listener (%d accepted)"
          % (len(loc), len(loc_ok)))
    # Verdicts alone could all be refusals (stale stamps, a wrong frame): most must pass the
    # listener's validation.
    check(len(loc_ok) >= 0.9 * len(loc), "%d of %d localization estimates accepted by the listener"
          % (len(loc_ok), len(loc)))

    faults = rows(os.path.join(rec, "faults.csv"))
    check(any(r.get("issue_name") == "estop" for r in faults),
          "faults topic: %s" % [r.get("issue_name") for r in faults])
    js = rows(os.path.join(rec, "joint_states.csv"))
    after = [r for r in js if f(r, "stamp_ns") * 1e-9 > t_estop + 0.1]
    damped = 0
    for r in after:
        kps = [f(r, k) for k in r if k.endswith(".kp_nm_per_rad")]
        kds = [f(r, k) for k in r if k.endswith(".kd_nm_s_per_rad")]
        reqs = [r[k] for k in r if k.endswith(".request")]
        if kps and all(v == 0.0 for v in kps) and all(v > 0.0 for v in kds) and all(
                q == "4" for q in reqs):
            damped += 1
    check(after and damped >= 0.9 * len(after),
          "joint setpoints after the e-stop: kp 0, kd > 0 in %d of %d samples"
          % (damped, len(after)))

    summary = rows(os.path.join(rec, "summary.csv"))
    gaps = {r["topic"]: r["gaps"] for r in summary if r.get("gaps") not in ("0", None)}
    est = [r for r in summary if r["topic"] == "estimator"]
    check(bool(summary) and not gaps, "recording: no gaps (%s estimator samples)%s"
          % (est[0]["samples"] if est else "?", "" if not gaps else " gaps: %s" % gaps))

    fw_path = os.path.join(out, "firmware.json")
    fw = json.load(open(fw_path)) if os.path.exists(fw_path) else {}
    lost = hil_check.motor_mode_losses(fw)
    check(bool(lost) and all(v == 0 for v in lost.values()),
          "the firmware lost no received frame while the drives were in motor mode (%s)"
          % ", ".join("%s %s" % kv for kv in lost.items()))
    # The firmware's side of the telemetry (firmware.json "dds"): every snapshot its real-time
    # loop handed over was published, and no write failed.
    dds = fw.get("dds") or {}
    failed = sum(t.get("write_failures", 0) for t in dds.get("topics", []))
    check(bool(dds) and dds.get("snapshots_dropped") == 0 and failed == 0
          and dds.get("snapshots_published") == dds.get("snapshots_pushed"),
          "telemetry: the firmware published all %s snapshots it took (%s dropped, %d failed "
          "writes, at most %s waiting of %s, latency max %.3f s)"
          % (dds.get("snapshots_pushed"), dds.get("snapshots_dropped"), failed,
             dds.get("ring_high_water"), dds.get("ring_capacity"),
             dds.get("publish_latency_max_s") or float("nan")))
    check(fw.get("exit_reason") == "SIGTERM" and fw.get("final_state") == "off",
          "SIGTERM: the firmware shut down cleanly (exit %s, final state %s)"
          % (fw.get("exit_reason"), fw.get("final_state")))
    # The shutdown as the drives saw it (the simulator's account of each drive at the end): every
    # drive heard "exit motor mode" and ended out of motor mode. Nothing else in this drill takes a
    # drive out of motor mode (the e-stop damps in motor mode), so the exits are the shutdown's.
    sim_path = os.path.join(out, "sim.json")
    sim = json.load(open(sim_path)) if os.path.exists(sim_path) else {}
    drives = sim.get("drives", [])
    not_out = [d["name"] for d in drives if d["motor_mode"] or d["motor_mode_exits"] < 1]
    check(bool(drives) and not not_out,
          "SIGTERM: every drive left motor mode (the simulator's drives: %d of %d%s)"
          % (len(drives) - len(not_out), len(drives),
             "" if not not_out else "; still in motor mode: %s" % ", ".join(not_out)))

    # The same in the bus capture, when the capture is complete: "exit motor mode" after the
    # signal on every drive's bus. A capture that lost frames (DROPCOUNT or stride-canlog's drop
    # count, a candump restart, or fewer frames than the simulator's devices exchanged) cannot show an absence; it is reported
    # with its numbers instead.
    drill_sigterm = re.search(r"^(\d+\.\d+) SIGTERM to the firmware", drill, re.M)
    if fw.get("buses") and drill_sigterm:
        t_term = float(drill_sigterm.group(1))
        _, joints = hil_check.load_config(config)
        log = os.path.join(out, "candump.log")
        frames = hil_check.read_candump(log, [b["interface"] for b in fw["buses"]])
        logged = sum(len(v) for v in frames.values())
        bus = sim.get("bus", {})
        exchanged = (bus.get("drive_frames_received", 0) + bus.get("drive_replies_sent", 0)
                     + bus.get("sensor_frames_sent", 0))
        drops = hil_check.capture_drops(out)
        err_path = os.path.join(out, "candump.err")
        err = open(err_path).read() if os.path.exists(err_path) else ""
        restarts = [line for line in err.splitlines() if "restarting" in line]
        complete = not drops and not restarts and logged >= exchanged
        missing = [j["name"] for j in joints if not any(
            fr[0] >= t_term and fr[1] == j["id"] and fr[2] == b"\xff" * 7 + b"\xfd"
            for fr in frames[j["bus"]])]
        print("     capture: %d frames logged, %d exchanged by the simulated devices, %d drop lines, "
              "%d candump restarts" % (logged, exchanged, len(drops), len(restarts)))
        if complete:
            check(not missing, "SIGTERM: exit motor mode sent to every drive after the signal%s"
                  % ("" if not missing else " (missing: %s)" % ", ".join(missing)))
        else:
            print("note the capture is incomplete; exit motor mode after the signal seen for %d of "
                  "%d drives%s" % (len(joints) - len(missing), len(joints),
                                   "" if not missing else " (not seen: %s)" % ", ".join(missing)))
            for line in (drops + restarts)[:5]:
                print("     %s" % line)
            for interface, fr in zip([b["interface"] for b in fw["buses"]],
                                     [frames[k] for k in sorted(frames)]):
                ts = [x[0] for x in fr]
                gaps = sorted(((b - a, a) for a, b in zip(ts, ts[1:])), reverse=True)[:3]
                print("     %s: %d frames, first %.3f, last %.3f, longest gaps %s" % (
                    interface, len(ts), ts[0] if ts else 0, ts[-1] if ts else 0,
                    ", ".join("%.3f s at %.3f" % g for g in gaps)))
    else:
        check(False, "SIGTERM: no signal in the drill log or no buses in the firmware's report")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
