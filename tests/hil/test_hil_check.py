#!/usr/bin/python3
"""hil_check.py's deadline verdict: which of the firmware's missed deadlines the guest's own
stalls account for (its top-priority monitor waking late, guestmon.json, or the one just above the
firmware, guestmon_above_fw.json), which the simulator's long periods account for (the firmware's
wake held off at its own priority), and which neither does."""
import json
import os
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import hil_check  # noqa: E402

PERIOD_S = 0.004


def firmware(misses, unlogged=0):
    """A firmware report's timing with these misses (scheduled time, wake latency us, compute us)."""
    logged = [{"cycle": k, "scheduled_monotonic_s": t, "wake_latency_us": w, "compute_us": c}
              for k, (t, w, c) in enumerate(misses)]
    return {"timing": {"deadline_misses": len(logged) + unlogged, "misses": logged}}


def write_monitor(run, late, name="guestmon.json"):
    """A monitor's report with these (woke_monotonic_s, late_ms) wakes, 2 ms period."""
    cpu = {"cpu": 0, "late": [{"woke_monotonic_s": t, "late_ms": ms} for t, ms in late]}
    with open(os.path.join(run, name), "w") as f:
        json.dump({"period_us": 2000, "stall_ms": 1.0, "cpus": [cpu]}, f)


class DeadlineVerdict(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.run = self.tmp.name

    def tearDown(self):
        self.tmp.cleanup()

    def test_no_monitor_report_means_no_stall_list(self):
        self.assertIsNone(hil_check.guest_stalls(self.run))

    def test_a_miss_during_a_guest_stall_is_the_platforms(self):
        # The guest could run nothing from 100.0005 s to 100.0085 s (the monitor woke 6 ms late,
        # one 2 ms period after it noticed); the cycle scheduled at 100.002 s woke 5 ms late.
        write_monitor(self.run, [(100.0085, 6.0)])
        stalls = hil_check.guest_stalls(self.run)
        self.assertEqual(len(stalls), 1)
        self.assertAlmostEqual(stalls[0][0], 100.0005)
        self.assertEqual(hil_check.split_misses(firmware([(100.002, 5000, 300)]), stalls,
                                                PERIOD_S), (1, 0, 0))

    def test_a_slow_cycle_while_the_guest_ran_is_the_firmwares(self):
        # Woken on time, computed for 5 ms; the guest's only stall was half a second earlier.
        write_monitor(self.run, [(99.5, 3.0)])
        stalls = hil_check.guest_stalls(self.run)
        self.assertEqual(hil_check.split_misses(firmware([(100.0, 100, 5000)]), stalls, PERIOD_S),
                         (0, 0, 1))

    def test_a_stall_just_after_the_cycle_ended_excuses_nothing(self):
        write_monitor(self.run, [(100.0120, 1.5)])  # stalled from 100.0085 s
        stalls = hil_check.guest_stalls(self.run)
        # Scheduled at 100.0 s, woke 200 us late, computed 4.5 ms: over by 100.0047 s.
        self.assertEqual(hil_check.split_misses(firmware([(100.0, 200, 4500)]), stalls, PERIOD_S),
                         (0, 0, 1))

    def test_a_miss_while_something_above_the_firmware_ran_is_the_platforms(self):
        # The top monitor saw nothing; the one just above the firmware woke 5 ms late (ksoftirqd,
        # say, held the CPU): the cycle that woke 4 ms late then is excused, a later one is not.
        write_monitor(self.run, [])
        write_monitor(self.run, [(100.0075, 5.0)], "guestmon_above_fw.json")
        stalls = hil_check.guest_stalls(self.run)
        self.assertEqual(len(stalls), 1)
        self.assertEqual(hil_check.split_misses(
            firmware([(100.002, 4000, 300), (101.0, 4000, 300)]), stalls, PERIOD_S), (1, 0, 1))

    def test_without_the_top_monitor_the_other_alone_is_no_account(self):
        write_monitor(self.run, [(100.0075, 5.0)], "guestmon_above_fw.json")
        self.assertIsNone(hil_check.guest_stalls(self.run))

    def test_misses_the_firmware_did_not_log_count_against_it(self):
        write_monitor(self.run, [(100.0085, 6.0)])
        stalls = hil_check.guest_stalls(self.run)
        self.assertEqual(hil_check.split_misses(firmware([(100.002, 5000, 300)], unlogged=3),
                                                stalls, PERIOD_S), (1, 0, 3))

    def test_a_wake_held_off_by_a_long_simulator_period_is_the_rigs(self):
        # The simulator's period ran from 99.999 s to 100.007 s; the cycle due at 100.002 s woke
        # just after it (5.3 ms late) and computed 600 us: 0.9 ms of its own, well in its period.
        write_monitor(self.run, [])
        stalls = hil_check.guest_stalls(self.run)
        busy = hil_check.simulator_busy(
            {"long_periods": [{"start_monotonic_s": 99.999, "end_monotonic_s": 100.007}]})
        self.assertEqual(hil_check.split_misses(firmware([(100.002, 5300, 600)]), stalls,
                                                PERIOD_S, busy), (0, 1, 0))

    def test_a_long_simulator_period_while_the_firmware_computed_excuses_nothing(self):
        # Woken on time, then 5 ms of computation: a simulator period that ran meanwhile (it could
        # only have had the CPU if the firmware gave it up) is no account of the firmware's.
        write_monitor(self.run, [])
        stalls = hil_check.guest_stalls(self.run)
        busy = [(100.001, 100.004)]
        self.assertEqual(hil_check.split_misses(firmware([(100.0, 100, 5000)]), stalls,
                                                PERIOD_S, busy), (0, 0, 1))

    def test_a_cycle_too_slow_even_without_the_wait_is_the_firmwares(self):
        # Held off 2 ms by the simulator, then 4.5 ms of its own computation: over its deadline
        # without the wait too.
        write_monitor(self.run, [])
        stalls = hil_check.guest_stalls(self.run)
        busy = [(99.999, 100.002)]
        self.assertEqual(hil_check.split_misses(firmware([(100.0, 2000, 4500)]), stalls,
                                                PERIOD_S, busy), (0, 0, 1))

    def test_a_report_without_long_periods_lists_none(self):
        self.assertEqual(hil_check.simulator_busy({}), [])
        self.assertEqual(hil_check.simulator_busy({"long_periods": None}), [])


if __name__ == "__main__":
    unittest.main()
