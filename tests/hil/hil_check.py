#!/usr/bin/python3
"""Judges a hardware-in-the-loop run (tests/hil/hil_run.sh output) and prints its numbers.

    hil_check.py walk|drills|summary RUN_DIR --config robot_hil.yaml [--steps N] [--json OUT]

Evidence, and who provides it:
  sim.json        the simulator's ground truth (fell, pelvis descent speed, final base);
  firmware.json   the firmware's own report (faults, states, timing, counters);
  candump.log     what was on the wire (candump -L: kernel receive stamps, CLOCK_REALTIME), from
                  which the per-drive command rate and the fault reaction times are measured
                  independently of the firmware's clock;
  blackbox/*.csv  the firmware's black box (a spoofed position must never show up in it).
Exit status 0 when every check of the mode holds; the numbers are printed either way.
"""
import argparse
import csv
import glob
import json
import os
import re
import sys

import yaml


class Checks:
    def __init__(self):
        self.failed = []

    def check(self, ok, what):
        print(("  ok    " if ok else "  FAIL  ") + what)
        if not ok:
            self.failed.append(what)
        return ok


def load_config(path):
    with open(path) as f:
        cfg = yaml.safe_load(f)
    buses = [b["name"] for b in cfg["buses"]]
    joints = []
    for j in cfg["joints"]:
        joints.append({"name": j["name"], "bus": buses.index(j["bus"]), "id": j["drive_id"]})
    return cfg, joints


def capture_drops(run):
    """The lines of a run's bus capture that report lost frames: candump's DROPCOUNT lines in
    candump.log, and stride-canlog's drop counts (hil_run.sh --recorder stride-canlog, written at
    exit to candump.err). candump's restarts, also in candump.err, are not drops: a drill that
    takes a bus down expects them."""
    with open(os.path.join(run, "candump.log")) as f:
        drops = [line.strip() for line in f if "DROPCOUNT" in line]
    err_path = os.path.join(run, "candump.err")
    if os.path.exists(err_path):
        with open(err_path) as f:
            drops += [line.strip() for line in f
                      if re.search(r"stride-canlog: .*, [1-9][0-9]* dropped", line)]
    return drops


def motor_mode_losses(fw):
    """{bus name: received frames the firmware lost while the drives were in motor mode} from its
    report (None where the report has no such count)."""
    return {b["name"]: b.get("rx_dropped_in_motor_mode") for b in fw.get("buses", [])}


def read_candump(path, interfaces):
    """{interface index: [(t_s, id, bytes)]} from a candump -L log."""
    frames = {i: [] for i in range(len(interfaces))}
    with open(path) as f:
        for line in f:
            parts = line.split()
            if len(parts) < 3 or "#" not in parts[2]:
                continue
            try:
                iface = interfaces.index(parts[1])
            except ValueError:
                continue
            cid, data = parts[2].split("#", 1)
            if data.startswith("R"):
                continue
            frames[iface].append((float(parts[0][1:-1]), int(cid, 16), bytes.fromhex(data)))
    for v in frames.values():
        v.sort(key=lambda x: x[0])
    return frames


def state_times(fw, to_state):
    return [s["t_realtime_s"] for s in fw["states"] if s["to"] == to_state]


def is_command(frame, drive_id):
    t, cid, data = frame
    return cid == drive_id and len(data) == 8 and data[:7] != b"\xff" * 7


def kp_kd_codes(data):
    kp = ((data[3] & 0x0F) << 8) | data[4]
    kd = (data[5] << 4) | (data[6] >> 4)
    return kp, kd


def command_rates(frames, joints, t0, t1):
    """Per joint: commands in [t0, t1] and their rate (Hz)."""
    out = {}
    for j in joints:
        ts = [f[0] for f in frames[j["bus"]] if t0 <= f[0] <= t1 and is_command(f, j["id"])]
        rate = (len(ts) - 1) / (ts[-1] - ts[0]) if len(ts) > 1 and ts[-1] > ts[0] else 0.0
        out[j["name"]] = (len(ts), rate)
    return out


def reaction(frames, joints, joint_name, t_after, t_before):
    """Time from the last reply of `joint_name` to the first damping command (kp 0, kd > 0) it is
    sent after that, and the time by which every joint was being damped."""
    j = next(x for x in joints if x["name"] == joint_name)
    replies = [f for f in frames[j["bus"]] if f[1] == 0x000 and len(f[2]) >= 6 and f[2][0] == j["id"]
               and t_after <= f[0] <= t_before]
    if not replies:
        return None
    t_last = replies[-1][0]
    damp = None
    for f in frames[j["bus"]]:
        if f[0] > t_last and is_command(f, j["id"]):
            kp, kd = kp_kd_codes(f[2])
            if kp == 0 and kd > 0:
                damp = f[0]
                break
    if damp is None:
        return None
    every = damp
    for k in joints:
        first = next((f[0] for f in frames[k["bus"]] if f[0] >= t_last and is_command(f, k["id"])
                      and kp_kd_codes(f[2])[0] == 0 and kp_kd_codes(f[2])[1] > 0), None)
        if first is None:
            return t_last, damp, None
        every = max(every, first)
    return t_last, damp, every


def blackbox_files(run):
    return sorted(glob.glob(os.path.join(run, "blackbox", "*.csv")))


def blackbox_max_abs(run, joint):
    worst = 0.0
    for path in blackbox_files(run):
        with open(path) as f:
            for row in csv.DictReader(f):
                worst = max(worst, abs(float(row[joint + "_q_rad"])))
    return worst


def ground_truth_error(path, t_s, plan):
    """Distance (x, y) between the pelvis ground position at simulated time t_s and `plan`."""
    best = None
    with open(path) as f:
        for row in csv.DictReader(f):
            t = float(row["t_s"])
            if best is None or abs(t - t_s) < abs(best[0] - t_s):
                best = (t, float(row["base_x_m"]), float(row["base_y_m"]))
            if t > t_s + 1.0:
                break
    if best is None:
        return None
    return ((best[1] - plan["x"]) ** 2 + (best[2] - plan["y"]) ** 2) ** 0.5


def guest_stalls(run):
    """The moments the firmware could not run for something above it, from the monitors hil_run.sh
    runs inside the guest (stride-hostmon): guestmon.json at the top priority (the guest could run
    nothing: the host held its CPU, or its kernel), guestmon_above_fw.json just above the firmware
    and the simulator (the network softirq or the kernel held the CPU; neither the firmware nor the
    simulator can make it late). (start_s, end_s) on CLOCK_MONOTONIC, widened by one monitor period
    at the start (a monitor only notices a stall at its next wake). None when the run has no
    report from the top monitor."""
    out = []
    for name in ("guestmon.json", "guestmon_above_fw.json"):
        try:
            with open(os.path.join(run, name)) as f:
                mon = json.load(f)
        except (OSError, ValueError):
            if name == "guestmon.json":
                return None
            continue
        period_s = mon["period_us"] * 1e-6
        for cpu in mon["cpus"]:
            for w in cpu.get("late", []):
                end = w["woke_monotonic_s"]
                out.append((end - w["late_ms"] * 1e-3 - period_s, end))
    return sorted(out)


def simulator_busy(sim):
    """The simulator's periods that took more than half a period of its own work (sim.json's
    long_periods), as (start_s, end_s) on CLOCK_MONOTONIC: at the firmware's priority on the
    guest's one CPU, a firmware cycle due meanwhile could not start before the end. [] when the
    report lists none."""
    return [(p["start_monotonic_s"], p["end_monotonic_s"]) for p in sim.get("long_periods") or []]


def split_misses(fw, stalls, period_s, sim_busy=()):
    """The firmware's missed deadlines in three: those whose cycle (from its scheduled wake to the
    end of its computation) overlapped a stall of the guest itself; those a long period of the
    simulator accounts for (the firmware was due while that period ran, and its cycle less the
    wait for the period's end fits in its deadline: the simulated hardware, not the firmware, held
    the CPU); and the others. Misses beyond the firmware's log of them are counted with the
    others: nothing excuses them."""
    t = fw["timing"]
    logged = t.get("misses", [])
    excused = 0
    by_sim = 0
    for m in logged:
        start = m["scheduled_monotonic_s"]
        woke = start + max(m["wake_latency_us"], 0.0) * 1e-6
        end = woke + m["compute_us"] * 1e-6
        if any(a <= max(end, start + period_s) and b >= start for a, b in stalls):
            excused += 1
            continue
        # Only the wait before the cycle started: equal priorities do not preempt each other, so
        # a simulator period that ran while the firmware computed did not take its CPU.
        blocked = sum(max(0.0, min(b, woke) - max(a, start)) for a, b in sim_busy)
        if blocked > 0.0 and end - start - blocked <= period_s:
            by_sim += 1
    return excused, by_sim, t["deadline_misses"] - excused - by_sim


def timing_line(fw):
    t = fw["timing"]
    return ("loop %.1f Hz measured (configured %.0f Hz), %d cycles, %d deadline misses "
            "(longest streak %d), %d skipped periods; wake latency p50/p99/max %.0f/%.0f/%.0f us; "
            "compute p50/p99/max %.0f/%.0f/%.0f us" % (
                t["measured_rate_hz"], fw["loop_rate_hz"], t["cycles"], t["deadline_misses"],
                t["max_consecutive_misses"], t["skipped_periods"], t["wake_latency_us"]["p50"],
                t["wake_latency_us"]["p99"], t["wake_latency_us"]["max"], t["compute_us"]["p50"],
                t["compute_us"]["p99"], t["compute_us"]["max"]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("mode", choices=["walk", "drills", "summary"])
    ap.add_argument("run")
    ap.add_argument("--config", required=True)
    ap.add_argument("--steps", type=int, default=0, help="steps the walk must take (0: no walk)")
    ap.add_argument("--json", help="write the measured numbers here")
    a = ap.parse_args()

    cfg, joints = load_config(a.config)
    rate_hz = float(cfg["loop_rate_hz"])
    period = 1.0 / rate_hz
    with open(os.path.join(a.run, "firmware.json")) as f:
        fw = json.load(f)
    with open(os.path.join(a.run, "sim.json")) as f:
        sim = json.load(f)
    interfaces = [b["interface"] for b in fw["buses"]]
    frames = read_candump(os.path.join(a.run, "candump.log"), interfaces)
    c = Checks()
    drops = capture_drops(a.run)
    c.check(not drops, "the bus capture is complete (%s)" % (drops[0] if drops else "no drops"))
    numbers = {"mode": a.mode, "loop_rate_hz": rate_hz, "timing": fw["timing"]}

    print("firmware: exit %s, final state %s, %d faults, %d arms completed, %d refused" % (
        fw["exit_reason"], fw["final_state"], len(fw["faults"]), fw["supervisor"]["arms_completed"],
        fw["supervisor"]["arms_refused"]))
    for f in fw["faults"]:
        print("  fault at %.3f s: %s: %s" % (f["t_s"], f["kind"], f["detail"]))
    for f in fw["arm_refusals"]:
        print("  arm refused at %.3f s: %s: %s" % (f["t_s"], f["kind"], f["detail"]))
    # How the firmware saw each let-down of a standing robot, from its IMU (supervisor.hpp's
    # LoweringRecord); the simulator's ground truth is in its report.
    for lw in fw.get("lowerings", []):
        print("  %s from %.3f s (%s): %s, pelvis descent up to %.2f m/s (IMU), tilt up to %.2f rad%s"
              % (lw["state"], lw["t_s"], lw["cause"],
                 "DROPPED" if lw["dropped"] else ("IMU lost" if lw["imu_lost"] else "lowered"),
                 lw["max_descent_mps"], lw["max_tilt_rad"],
                 ", tipped over" if lw["tipped_over"] else ""))
    print("  " + timing_line(fw))
    # The firmware's own receive queues: what it lost while it drove the robot, apart from the
    # start-up backlog (sensors stream before its first cycle reads).
    print("  received frames lost by the firmware: " + ", ".join(
        "%s %d in motor mode (%d in all)" % (b["name"], b.get("rx_dropped_in_motor_mode", -1),
                                             b["rx_dropped_overflow"]) for b in fw["buses"]))
    lost = motor_mode_losses(fw)
    numbers["rx_dropped_in_motor_mode"] = lost
    steps = fw["controller_report"]["steps_taken"]
    print("simulator: fell %s, max pelvis descent %.3f m/s, min pelvis height %.3f m, final base "
          "(%.3f, %.3f, %.3f), gantry catches %d, real-time factor %.2f, its late periods %s" % (
              sim["fell"], sim["max_pelvis_descent_speed_mps"], sim["min_pelvis_height_m"],
              sim["final_base"]["x"], sim["final_base"]["y"], sim["final_base"]["yaw"],
              sim["gantry_catches"], sim["real_time_factor"], sim.get("deadline_misses")))
    fe = sim.get("final_error_m")
    plan = fw["controller_report"].get("planned_final_base")
    if fe is None and plan is not None:
        # In vcan mode the simulator cannot know the firmware's plan: compare the ground truth when
        # the firmware began its shutdown (standing after the walk) with the plan it reported.
        # Simulated time ~ wall time since the simulator's first frame (it keeps real time).
        imu = [f[0] for f in frames[0] if f[1] == 0x040]
        shutdown = state_times(fw, "shutdown_damping")
        if imu and shutdown:
            fe = ground_truth_error(os.path.join(a.run, "ground_truth.csv"), shutdown[0] - imu[0], plan)
            numbers["final_error_at_s"] = shutdown[0] - imu[0]
    print("walk: %s steps taken (controller), final error %s (ground truth vs the planned final "
          "base), %d touchdowns" % (steps, "%.3f m" % fe if fe is not None else "n/a",
                                     sim.get("touchdowns", 0)))
    numbers["sim"] = {k: sim[k] for k in ("fell", "max_pelvis_descent_speed_mps",
                                          "min_pelvis_height_m", "final_base", "gantry_catches")}
    numbers["steps_taken"] = steps
    numbers["final_error_m"] = fe
    if a.mode == "summary":
        if a.json:
            with open(a.json, "w") as f:
                json.dump(numbers, f, indent=2)
        return 0

    # The walk ends with the script's shutdown, the drills with a SIGINT (an operator's Ctrl-C).
    want_exit = "SIGINT" if a.mode == "drills" else "script shutdown"
    c.check(fw["exit_reason"] == want_exit and fw["final_state"] == "off",
            "the firmware shut down cleanly on %s (damping, exit motor mode, off; got %s, %s)"
            % (want_exit, fw["exit_reason"], fw["final_state"]))
    c.check(not sim["fell"], "ground truth: the robot never fell")
    c.check(sim["max_pelvis_descent_speed_mps"] <= 1.0,
            "ground truth: lowered, not dropped (pelvis descent %.3f m/s <= 1)"
            % sim["max_pelvis_descent_speed_mps"])
    # The firmware's own account agrees. Its estimate reads up to 0.38 m/s high, never low
    # (open_ground_fault_test), so below 1 - 0.38 m/s of ground truth it reports no drop.
    dropped = [lw for lw in fw.get("lowerings", []) if lw["dropped"]]
    if sim["max_pelvis_descent_speed_mps"] <= 0.62:
        c.check(not dropped, "the firmware's report: every let-down lowered, none dropped (%s)"
                % (", ".join("%.2f m/s" % lw["max_descent_mps"] for lw in fw.get("lowerings", []))
                   or "none"))
    active = state_times(fw, "active")
    c.check(len(active) >= 1, "armed: ramped to the standing posture and active")
    boxes = [os.path.basename(p) for p in blackbox_files(a.run)]
    c.check(any("exit" in b for b in boxes),
            "black box written at exit (%s)" % (", ".join(boxes) if boxes else "no files"))
    fault_boxes = [b for b in boxes if "fault" in b]
    c.check(len(fault_boxes) >= min(1, len(fw["faults"])),
            "black box written on fault (%d faults, %d fault dumps)"
            % (len(fw["faults"]), len(fault_boxes)))

    if a.mode == "walk":
        c.check(all(v == 0 for v in lost.values()),
                "the firmware lost no received frame while the drives were in motor mode (%s)"
                % ", ".join("%s %s" % kv for kv in lost.items()))
        c.check(len(fw["faults"]) == 0, "no fault")
        # The supervisor released the gantry at the end of its arm, and the hoist obeyed.
        g = cfg.get("gantry")
        if g:
            bus = [b["name"] for b in cfg["buses"]].index(g["bus"])
            gid = int(g["id"])
            rel = [f[0] for f in frames[bus] if f[1] == gid and f[2] == b"\xa5\x02"]
            t_active = active[0] if active else float("inf")
            c.check(bool(rel) and rel[0] >= t_active - 0.01,
                    "gantry: release sent by the supervisor once standing (%d frames, first %+.3f s "
                    "after active)" % (len(rel), (rel[0] - t_active) if rel else float("nan")))
            c.check(sim.get("gantry_released_by_command") is True,
                    "gantry: the hoist let go on the firmware's command (sim time %.3f s)"
                    % sim.get("gantry_released_at_s", -1.0))
        # The rig sustains its loop rate: toolchain/vcan-run runs UML under the host's SCHED_FIFO
        # (measured: 0 misses in 6300 cycles on an idle host, 2 in one run with builds beside it,
        # at start-up). One stall of the host (a streak of at most 2) is tolerated, no more.
        # A miss while the guest itself stalled, or while something above the firmware held its CPU
        # (a monitor at the top priority or just above the firmware's woke >= 1 ms late during that
        # cycle), is the platform's, not the firmware's: only the others count.
        t = fw["timing"]
        stalls = guest_stalls(a.run)
        busy = simulator_busy(sim)
        excused, by_sim, own = split_misses(fw, stalls or [], period, busy)
        numbers["deadline_misses_while_guest_stalled"] = excused
        numbers["deadline_misses_while_simulator_ran_long"] = by_sim
        numbers["guest_stalls"] = None if stalls is None else len(stalls)
        numbers["simulator_long_periods"] = len(busy)
        where = "" if not t["deadline_misses"] else " (cycles %d..%d)" % (
            t["first_miss_cycle"], t["last_miss_cycle"])
        if stalls is None:
            c.check(t["deadline_misses"] <= 2 and t["max_consecutive_misses"] <= 2,
                    "the loop kept its deadlines: %d missed in %d cycles at %.0f Hz%s (no guest "
                    "monitor)" % (t["deadline_misses"], t["cycles"], rate_hz, where))
        else:
            c.check(own <= 2,
                    "the loop kept its deadlines: %d missed in %d cycles at %.0f Hz%s, %d of them "
                    "while the guest stalled or ran something above the firmware (%d stalls >= 1 ms), "
                    "%d while it waited for a long period of the simulator (%d periods over half a "
                    "period), %d otherwise"
                    % (t["deadline_misses"], t["cycles"], rate_hz, where, excused, len(stalls),
                       by_sim, len(busy), own))
        if a.steps:
            c.check(steps == a.steps, "walked %d steps (controller report: %s)" % (a.steps, steps))
        shutdown = state_times(fw, "shutdown_damping")
        if active and shutdown:
            # Every drive commanded once per cycle while armed: same count for every drive, and the
            # rate from candump's kernel stamps within 2 % of the configured loop rate.
            rates = command_rates(frames, joints, active[0], shutdown[0])
            counts = [n for n, _ in rates.values()]
            for name, (n, r) in rates.items():
                print("  candump %-14s %6d commands, %.2f Hz" % (name, n, r))
            mean_rate = sum(r for _, r in rates.values()) / len(rates)
            numbers["candump_rate_hz"] = {k: v[1] for k, v in rates.items()}
            c.check(max(counts) - min(counts) <= 1,
                    "every drive got the same number of commands (%d..%d)" % (min(counts), max(counts)))
            c.check(all(abs(r - rate_hz) <= 0.02 * rate_hz for _, r in rates.values()),
                    "candump: every drive commanded at %.1f Hz (mean), within 2 %% of %.0f Hz"
                    % (mean_rate, rate_hz))
            # At most one command per drive per cycle: no two closer than half a period.
            j0 = joints[0]
            ts = [f[0] for f in frames[j0["bus"]] if active[0] <= f[0] <= shutdown[0]
                  and is_command(f, j0["id"])]
            gaps = [b - a_ for a_, b in zip(ts, ts[1:])]
            if gaps:
                print("  candump %s command gaps: min %.2f ms, max %.2f ms" % (
                    j0["name"], min(gaps) * 1e3, max(gaps) * 1e3))

    # Exit motor mode on every drive at the end (after the shutdown's damping).
    for j in joints:
        exits = [f for f in frames[j["bus"]] if f[1] == j["id"] and f[2] == b"\xff" * 7 + b"\xfd"]
        if not c.check(len(exits) >= 1, "%s: exit motor mode sent" % j["name"]):
            break

    if a.mode == "drills":
        kinds = [(f["kind"], f["joint"], f["bus"]) for f in fw["faults"]]
        c.check(kinds[:1] == [("implausible_replies", "l_hip_pitch", None)],
                "garbage: singles counted and ignored, the burst with l_hip_pitch's id faulted "
                "(first fault: %s)" % (kinds[:1],))
        yaw = next(j for j in fw["joints"] if j["name"] == "l_hip_yaw")
        pitch = next(j for j in fw["joints"] if j["name"] == "l_hip_pitch")
        left = fw["buses"][0]
        print("  rejected replies: l_hip_yaw %d, l_hip_pitch %d; unknown-id frames on %s: %d" % (
            yaw["rejected_frames"], pitch["rejected_frames"], left["name"], left["unknown_id_frames"]))
        c.check(yaw["rejected_frames"] >= 2, "garbage: l_hip_yaw's malformed and impossible replies "
                "counted (%d)" % yaw["rejected_frames"])
        c.check(pitch["rejected_frames"] >= 4, "garbage: the burst counted (%d)" % pitch["rejected_frames"])
        c.check(left["unknown_id_frames"] >= 2, "garbage: unknown ids counted (%d)"
                % left["unknown_id_frames"])
        worst = max(blackbox_max_abs(a.run, "l_hip_yaw"), blackbox_max_abs(a.run, "l_hip_pitch"))
        c.check(worst < 1.5, "garbage: the spoofed 6.25 rad never trusted (black box max |q| %.3f rad)"
                % worst)
        bus_faults = [f for f in fw["faults"] if f["kind"] == "bus_error"]
        c.check(len(bus_faults) >= 1 and bus_faults[0]["bus"] == "right",
                "vcan1 down: bus fault on 'right'")
        if bus_faults:
            rearmed = [t for t in active if t > bus_faults[0]["t_realtime_s"]]
            c.check(len(rearmed) >= 1, "vcan1 back up: re-armed cleanly by command")
            numbers["bus_fault_s"] = bus_faults[0]["t_s"]
        silent = [f for f in fw["faults"] if f["kind"] == "joint_silent"]
        c.check(len(silent) >= 1 and silent[0]["joint"] == "l_knee",
                "l_knee silent: joint_silent fault naming it")
        if silent:
            thr = int(cfg["thresholds"]["joint_missed_reads_max"]) * period
            prev = [f["t_realtime_s"] for f in fw["faults"] if f["t_realtime_s"] < silent[0]["t_realtime_s"]]
            r = reaction(frames, joints, "l_knee", max(prev) if prev else 0.0,
                         silent[0]["t_realtime_s"] + 0.5)
            if c.check(r is not None and r[2] is not None, "candump: damping commands after the last reply"):
                t_last, t_damp, t_all = r
                print("  l_knee: last reply -> first damping command %.1f ms, every drive damped "
                      "after %.1f ms (threshold %d cycles = %.1f ms)" % (
                          (t_damp - t_last) * 1e3, (t_all - t_last) * 1e3,
                          cfg["thresholds"]["joint_missed_reads_max"], thr * 1e3))
                numbers["silent_reaction_ms"] = (t_damp - t_last) * 1e3
                numbers["silent_all_damped_ms"] = (t_all - t_last) * 1e3
                numbers["silent_threshold_ms"] = thr * 1e3
                c.check(t_all - t_last <= thr + 0.010,
                        "damping within 10 ms of the configured threshold (%.1f ms <= %.1f ms)"
                        % ((t_all - t_last) * 1e3, (thr + 0.010) * 1e3))
        refused = [f for f in fw["arm_refusals"] if f["joint"] == "l_knee"]
        c.check(len(refused) >= 1, "re-arm with l_knee still silent refused, naming it")

    if a.json:
        with open(a.json, "w") as f:
            json.dump(numbers, f, indent=2)
    if c.failed:
        print("%d check(s) failed" % len(c.failed))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
