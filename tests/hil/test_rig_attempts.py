#!/usr/bin/python3
"""rig_attempts.py's verdicts, with a stand-in monitor that reports a host of our choosing and
commands that pass or fail on the attempt of our choosing (the real monitor is measured by the HIL
tests themselves)."""
import json
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import rig_attempts  # noqa: E402

FAKE_MON = r'''#!/usr/bin/python3
import json, signal, sys, time
out = sys.argv[sys.argv.index("--out") + 1]
stall = open(sys.argv[0] + ".stall").read()
stall_ms = float(stall) if stall != "none" else 0.0
def done(*_):
    if stall == "none":
        sys.exit(0)  # a monitor that wrote nothing
    cpu = {"cpu": 0, "pinned": True, "realtime": True, "wakes": 100, "p50_us": 50, "p99_us": 200,
           "max_us": stall_ms * 1000, "over_5ms": 0, "over_10ms": 0,
           "over_20ms": int(stall_ms >= 20), "steal_s": 0.0,
           "worst": [{"t_s": 1.0, "late_ms": stall_ms}] if stall_ms >= 5 else []}
    json.dump({"duration_s": 10.0, "period_us": 1000, "prio": 21, "cpus": [cpu]}, open(out, "w"))
    sys.exit(0)
signal.signal(signal.SIGTERM, done)
while True:
    time.sleep(0.05)
'''


def report(max_ms, steal_s=0.0, duration_s=10.0):
    return {"duration_s": duration_s, "cpus": [
        {"cpu": 0, "realtime": True, "max_us": 100.0, "p99_us": 50.0, "over_20ms": 0,
         "steal_s": 0.0, "worst": []},
        {"cpu": 1, "realtime": True, "max_us": max_ms * 1000, "p99_us": 80.0,
         "over_20ms": int(max_ms >= 20), "steal_s": steal_s, "worst": []}]}


class HostVerdict(unittest.TestCase):
    def test_quiet_host_is_healthy(self):
        healthy, summary = rig_attempts.host_verdict(report(3.0), 20.0, 0.02)
        self.assertTrue(healthy, summary)

    def test_one_late_wake_on_any_cpu_is_a_stall(self):
        healthy, summary = rig_attempts.host_verdict(report(25.0), 20.0, 0.02)
        self.assertFalse(healthy)
        self.assertIn("25.0 ms late (cpu 1)", summary)

    def test_steal_above_the_fraction_is_a_stall(self):
        self.assertFalse(rig_attempts.host_verdict(report(3.0, steal_s=0.5), 20.0, 0.02)[0])
        self.assertTrue(rig_attempts.host_verdict(report(3.0, steal_s=0.1), 20.0, 0.02)[0])


class Attempts(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.mon = os.path.join(self.tmp.name, "mon")
        with open(self.mon, "w") as f:
            f.write(FAKE_MON)
        os.chmod(self.mon, 0o755)
        self.count = os.path.join(self.tmp.name, "count")

    def tearDown(self):
        self.tmp.cleanup()

    def run_with(self, stall_ms, pass_on_attempt, guest_wake_us=None, guest_busy=None,
                 normal_wait_ms=None, normal_wait_pct=1.0):
        """rig_attempts over a command that fails until attempt pass_on_attempt (0: never),
        printing the firmware's wake latency line with guest_wake_us as its max (None: no line),
        hil_run's account of the guest's CPU at guest_busy % and of the longest wait outside real
        time, normal_wait_ms, with normal_wait_pct % of the run in long waits (None: no line)."""
        with open(self.mon + ".stall", "w") as f:
            f.write(str(stall_ms))
        wake = ("echo 'wake latency: n=100 mean 1.0 us, p50 1.0 us, p99 2.0 us, max %.1f us'; "
                % guest_wake_us) if guest_wake_us is not None else ""
        if guest_busy is not None:
            wake += "echo \"hil_run: the guest's CPU was %d %% busy\"; " % guest_busy
        if normal_wait_ms is not None:
            wake += ("echo 'hil_run: processes outside real time waited up to %d ms for the CPU "
                     "(0 waits >= 500 ms, 1.0 s in waits >= 50 ms, %.1f %% of the run)'; "
                     % (normal_wait_ms, normal_wait_pct))
        cmd = wake + ('n=$(( $(cat %s 2>/dev/null || echo 0) + 1 )); echo $n > %s; '
                      '[ %d -ne 0 ] && [ $n -ge %d ]') % (self.count, self.count, pass_on_attempt,
                                                          max(pass_on_attempt, 1))
        p = subprocess.run([sys.executable, os.path.join(HERE, "rig_attempts.py"), "--hostmon",
                            self.mon, "--attempts", "3", "--", "bash", "-c", cmd],
                           capture_output=True, text=True, timeout=60)
        with open(self.count) as f:
            return p.returncode, int(f.read()), p.stdout

    def test_a_pass_ends_at_once(self):
        rc, n, _ = self.run_with(50.0, 1)
        self.assertEqual((rc, n), (0, 1))

    def test_a_failure_on_a_quiet_host_is_not_repeated(self):
        rc, n, out = self.run_with(2.0, 0)
        self.assertNotEqual(rc, 0)
        self.assertEqual(n, 1, out)
        self.assertIn("on a host that kept real time", out)

    def test_a_failure_on_a_stalled_host_is_repeated(self):
        rc, n, out = self.run_with(50.0, 2)
        self.assertEqual((rc, n), (0, 2), out)
        self.assertIn("inconclusive", out)

    def test_without_the_hosts_account_a_failure_stands(self):
        rc, n, out = self.run_with("none", 0)
        self.assertNotEqual(rc, 0)
        self.assertEqual(n, 1, out)
        self.assertIn("host not measured", out)

    def test_every_attempt_stalled_is_skipped_saying_so(self):
        rc, n, out = self.run_with(50.0, 0)
        self.assertEqual(rc, rig_attempts.SKIPPED)
        self.assertEqual(n, 3)
        self.assertIn("the firmware was not tested", out)

    def test_a_failure_while_the_guest_stalled_is_repeated(self):
        # The host woke on time, the firmware's loop inside the guest 25 ms late.
        rc, n, out = self.run_with(2.0, 2, guest_wake_us=25000.0)
        self.assertEqual((rc, n), (0, 2), out)
        self.assertIn("woke up to 25.0 ms late", out)
        self.assertIn("inconclusive", out)

    def test_a_failure_with_the_guest_on_time_stands(self):
        rc, n, out = self.run_with(2.0, 0, guest_wake_us=900.0)
        self.assertNotEqual(rc, 0)
        self.assertNotEqual(rc, rig_attempts.SKIPPED)
        self.assertEqual(n, 1, out)
        self.assertIn("on a host that kept real time", out)

    def test_a_failure_with_the_guests_cpu_saturated_is_repeated(self):
        rc, n, out = self.run_with(2.0, 2, guest_wake_us=900.0, guest_busy=92)
        self.assertEqual((rc, n), (0, 2), out)
        self.assertIn("its CPU 92 % busy", out)
        self.assertIn("inconclusive", out)

    def test_a_failure_with_cpu_to_spare_in_the_guest_stands(self):
        rc, n, out = self.run_with(2.0, 0, guest_wake_us=900.0, guest_busy=66)
        self.assertNotEqual(rc, 0)
        self.assertNotEqual(rc, rig_attempts.SKIPPED)
        self.assertEqual(n, 1, out)
        self.assertIn("on a host that kept real time", out)

    def test_a_failure_with_processes_outside_real_time_starved_is_repeated(self):
        rc, n, out = self.run_with(2.0, 2, guest_wake_us=900.0, guest_busy=70,
                                   normal_wait_ms=8300)
        self.assertEqual((rc, n), (0, 2), out)
        self.assertIn("a wait of up to 8300 ms", out)
        self.assertIn("inconclusive", out)

    def test_a_failure_with_processes_outside_real_time_often_kept_waiting_is_repeated(self):
        # CI's starved comms_dds_hil, no single wait of 2 s: 11 % of the run in waits >= 50 ms at
        # 80 % busy; 3.5 % at 81 %, the firmware's loop on time.
        for wake_us, busy, wait_ms, pct in ((900.0, 80, 1511, 11.0), (4300.0, 81, 375, 3.5)):
            with self.subTest(pct=pct):
                if os.path.exists(self.count):
                    os.remove(self.count)  # each case's attempts count from 1
                rc, n, out = self.run_with(2.0, 2, guest_wake_us=wake_us, guest_busy=busy,
                                           normal_wait_ms=wait_ms, normal_wait_pct=pct)
                self.assertEqual((rc, n), (0, 2), out)
                self.assertIn("%.1f %% of the run in waits >= 50 ms" % pct, out)
                self.assertIn("inconclusive", out)

    def test_a_failure_with_processes_outside_real_time_served_stands(self):
        rc, n, out = self.run_with(2.0, 0, guest_wake_us=900.0, guest_busy=70,
                                   normal_wait_ms=900)
        self.assertNotEqual(rc, 0)
        self.assertNotEqual(rc, rig_attempts.SKIPPED)
        self.assertEqual(n, 1, out)
        self.assertIn("on a host that kept real time", out)

    def test_the_latest_wake_of_every_firmware_run_counts(self):
        lines = ["x\n", "wake latency: n=5 mean 1 us, p50 1 us, p99 2 us, max 1200.0 us\n",
                 "  wake latency: n=5 mean 1 us, p50 1 us, p99 2 us, max 31000.5 us\n"]
        self.assertAlmostEqual(rig_attempts.guest_worst_wake_ms(lines), 31.0005)
        self.assertIsNone(rig_attempts.guest_worst_wake_ms(["no such line\n"]))


if __name__ == "__main__":
    unittest.main()
