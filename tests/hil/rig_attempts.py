#!/usr/bin/python3
"""Runs a real-time HIL test and tells a firmware failure from a host that stopped keeping time.

    rig_attempts.py --hostmon BIN [--attempts N] [--max-stall-ms MS] [--max-steal F]
                    [--max-guest-wake-ms MS] [--max-guest-busy PCT] -- CMD...

The HIL tests run the firmware and the simulated robot inside user-mode Linux in real time. When
the machine under them stalls (a hypervisor giving the CPU to someone else for 0.1-0.8 s was seen
on this project's CI machines), the firmware and the simulator stop together and the run fails on
deadline misses and stale sensors that say nothing about the firmware. stride-hostmon measures,
outside user-mode Linux and above its priority, what real time the host itself could give.

The guest can stall where the host does not: its processes are ordinary host processes, and
what the host does to them (DAMON's sampling of their memory, which toolchain/vcan-run pauses
where it can) slows the guest while the host's own threads wake on time: the firmware's loop
woke up to 35 ms late inside the guest with the host's monitor at 3-15 ms. The firmware prints
its own wake latency at exit ("wake latency: ... max X us"), read from CMD's output: a wake at least --max-guest-wake-ms late
(default 10 ms, two and a half periods at robot_hil.yaml's 250 Hz) is a platform that did not
keep real time either.

The guest has one CPU, and the real-time tasks in it (firmware, simulator, the kernel's network
softirq) come first: what is left goes to everything else, the Fast DDS tools included. hil_run.sh
prints how busy that CPU was ("hil_run: the guest's CPU was N % busy"): a failure with the CPU at
least --max-guest-busy percent busy (default 85) is a platform that left the processes outside
real time too little to run on (measured on this project's CI machine: the DDS demo's run at
92 %, commands taking 5-20 s from stride-cmd to the firmware; the walk without DDS at 66 %).

hil_run.sh also runs a monitor outside real time in the guest (an ordinary nice-0 thread) and
prints how long it waited for the CPU at worst and what share of the run it spent in waits of
50 ms or more ("hil_run: processes outside real time waited up to N ms ..., P % of the run"). A
failure with a wait of at least --max-guest-normal-wait-ms (default 2000, the age at which the
firmware rejects a command as stale), or with at least --max-guest-normal-wait-pct of the run
in such waits (default 3), is a platform that starved the processes outside real time (the
Fast DDS tools, the firmware's DDS threads), whatever the firmware did. Measured on this
machine, the monitor started once the simulator is up: runs that passed, 0.0-0.2 % of the run
(comms_dds_hil 0.1 %) and once 2.7 % (hil_drills); CI's comms_dds_hil in the mode where the
firmware's telemetry falls seconds behind and commands never get through, 3.5 %, 3.9 %, 6.0 %
and 11 % (at 80-91 % busy; with 3.5 % the firmware's loop woke at most 4.3 ms late, so nothing
else called that run inconclusive).

Every attempt runs CMD with stride-hostmon beside it. An attempt that passes ends the test: passed.
An attempt that fails on a platform that kept time ends it: failed, with CMD's status. Only an
attempt that fails while the host stalled (a wake on any CPU at least MS late, or steal time above
the fraction F of the run on any CPU), or while the guest stalled or was saturated, is
inconclusive and runs again, up to N attempts in all; if every attempt was inconclusive the
firmware was not tested: the test is skipped (status 77, ctest's SKIP_RETURN_CODE), saying so,
never passed.
"""
import re
import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time


def host_verdict(report, max_stall_ms, max_steal):
    """(healthy, one-line summary) from stride-hostmon's JSON report."""
    duration = max(report.get("duration_s", 0.0), 1e-9)
    worst = max(report["cpus"], key=lambda c: c["max_us"])
    steal_frac = max((c["steal_s"] / duration for c in report["cpus"] if c["steal_s"] >= 0),
                     default=0.0)
    stalls = sum(c["over_20ms"] for c in report["cpus"])
    rt = all(c["realtime"] for c in report["cpus"])
    summary = (f"host over {duration:.0f} s: worst wake {worst['max_us'] / 1000:.1f} ms late "
               f"(cpu {worst['cpu']}), wake p99 "
               f"{max(c['p99_us'] for c in report['cpus']) / 1000:.2f} ms, {stalls} stall(s) "
               f">= 20 ms, steal {100 * steal_frac:.1f} %"
               + ("" if rt else " (monitor not real-time: latencies are an upper bound)"))
    if worst["worst"]:
        summary += "; worst at " + ", ".join(
            f"{s['t_s']:.1f} s ({s['late_ms']:.0f} ms)" for s in worst["worst"][:4])
    healthy = worst["max_us"] < max_stall_ms * 1000 and steal_frac <= max_steal
    return healthy, summary


WAKE_RE = re.compile(r"^wake latency: .*\bmax ([0-9.]+) us")
SKIPPED = 77  # ctest's SKIP_RETURN_CODE for these tests


BUSY_RE = re.compile(r"^hil_run: the guest's CPU was ([0-9.]+) % busy")
NORMAL_WAIT_RE = re.compile(r"^hil_run: processes outside real time waited up to ([0-9.]+) ms")
NORMAL_SHARE_RE = re.compile(r"^hil_run: processes outside real time .*, ([0-9.]+) % of the run\)")


def largest(lines, pattern):
    """The largest number pattern's group captures in any of CMD's lines (None: no line matched);
    CMD may run the firmware more than once."""
    values = [float(m.group(1)) for m in (pattern.match(line.strip()) for line in lines) if m]
    return max(values) if values else None


def guest_worst_wake_ms(lines):
    """The latest wake any firmware run in CMD's output reported, ms (None: none reported)."""
    us = largest(lines, WAKE_RE)
    return None if us is None else us / 1000.0


def guest_busy_pct(lines):
    """How busy the guest's CPU was over the busiest run in CMD's output, % (None: not reported)."""
    return largest(lines, BUSY_RE)


def guest_normal_wait_ms(lines):
    """The longest a process outside real time waited for the guest's CPU, ms (None: not
    reported)."""
    return largest(lines, NORMAL_WAIT_RE)


def guest_normal_wait_pct(lines):
    """The share of the run a process outside real time spent in waits of 50 ms or more, %
    (None: not reported)."""
    return largest(lines, NORMAL_SHARE_RE)


def run_attempt(args, cmd, attempt, tmp):
    report_path = os.path.join(tmp, f"hostmon_{attempt}.json")
    mon = subprocess.Popen([args.hostmon, "--prio", str(args.prio), "--out", report_path])
    time.sleep(0.2)  # the monitor's threads are up before the rig starts
    if mon.poll() is not None:
        sys.exit(f"rig_attempts: stride-hostmon exited at start (status {mon.returncode})")
    lines = []
    try:
        # CMD's output passes through as it comes, and is read for the firmware's wake latency.
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                             errors="replace")
        for line in p.stdout:
            sys.stdout.write(line)
            sys.stdout.flush()
            lines.append(line)
        rc = p.wait()
    finally:
        mon.send_signal(signal.SIGTERM)
        try:
            mon.wait(timeout=10)
        except subprocess.TimeoutExpired:
            mon.kill()
            mon.wait()
    try:
        with open(report_path, encoding="utf-8") as f:
            report = json.load(f)
    except (OSError, ValueError) as e:
        print(f"rig_attempts: no report from stride-hostmon ({e})", flush=True)
        report = None
    return (rc, report, guest_worst_wake_ms(lines), guest_busy_pct(lines),
            guest_normal_wait_ms(lines), guest_normal_wait_pct(lines))


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--hostmon", required=True, help="the stride-hostmon executable")
    ap.add_argument("--attempts", type=int, default=3)
    ap.add_argument("--max-stall-ms", type=float, default=20.0,
                    help="a wake this late on any CPU makes the host unhealthy")
    ap.add_argument("--max-steal", type=float, default=0.02,
                    help="steal time above this fraction of the run on any CPU: unhealthy")
    ap.add_argument("--max-guest-wake-ms", type=float, default=10.0,
                    help="a firmware loop that woke this late inside the guest: the guest stalled")
    ap.add_argument("--max-guest-busy", type=float, default=85.0,
                    help="the guest's CPU at least this busy (%%): saturated, too little left")
    ap.add_argument("--max-guest-normal-wait-ms", type=float, default=2000.0,
                    help="a process outside real time that waited this long for the guest's CPU: "
                         "the guest starved them")
    ap.add_argument("--max-guest-normal-wait-pct", type=float, default=3.0,
                    help="this share of the run (%%) in waits >= 50 ms outside real time: the "
                         "guest starved them")
    ap.add_argument("--prio", type=int, default=int(os.environ.get("STRIDE_UML_RT", "20")) + 1,
                    help="the monitor's SCHED_FIFO priority (default: above user-mode Linux's)")
    ap.add_argument("cmd", nargs=argparse.REMAINDER)
    args = ap.parse_args()
    cmd = args.cmd[1:] if args.cmd[:1] == ["--"] else args.cmd
    if not cmd or args.attempts < 1:
        ap.error("give --attempts >= 1 and a command after --")
    with tempfile.TemporaryDirectory(prefix="rig_attempts.") as tmp:
        for attempt in range(1, args.attempts + 1):
            rc, report, guest_ms, busy, normal_ms, normal_pct = run_attempt(
                args, cmd, attempt, tmp)
            if report is None:
                # Without the host's account a failure cannot be blamed on it: it stands.
                healthy, summary = True, "host not measured"
            else:
                healthy, summary = host_verdict(report, args.max_stall_ms, args.max_steal)
                # What CMD said of the guest: each at or past its limit makes the platform the
                # one that failed.
                for value, limit, text in (
                        (guest_ms, args.max_guest_wake_ms,
                         "; guest: the firmware's loop woke up to {:.1f} ms late"),
                        (busy, args.max_guest_busy, ", its CPU {:.0f} % busy"),
                        (normal_ms, args.max_guest_normal_wait_ms,
                         ", outside real time a wait of up to {:.0f} ms for it"),
                        (normal_pct, args.max_guest_normal_wait_pct,
                         " and {:.1f} % of the run in waits >= 50 ms")):
                    if value is None:
                        continue
                    summary += text.format(value)
                    if value >= limit:
                        healthy = False
            tag = f"rig_attempts: attempt {attempt}/{args.attempts}"
            if rc == 0:
                print(f"{tag}: passed; {summary}", flush=True)
                return 0
            if healthy:
                print(f"{tag}: FAILED (status {rc}) on a host that kept real time; {summary}",
                      flush=True)
                return rc if rc != SKIPPED else 1
            print(f"{tag}: failed (status {rc}) while the platform stalled, inconclusive; "
                  f"{summary}", flush=True)
        print(f"rig_attempts: SKIPPED: every one of {args.attempts} attempts failed on a stalled "
              "platform: the firmware was not tested; run again on a quieter machine", flush=True)
        return SKIPPED


if __name__ == "__main__":
    sys.exit(main())
