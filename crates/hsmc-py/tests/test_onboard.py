"""The IMU EKF from Python: ``sensors=`` and ``estimator=`` as the CLI's
flags, and ``hsmc.ImuFlightController`` on samples and fixes as they come.

Run: HSMC_BIN=target/release/hsmc python -m unittest discover crates/hsmc-py/tests
"""

import os
import tempfile
import unittest

import numpy as np

import hsmc

from cli_files import cell, cli, read_csv


class SensorArguments(unittest.TestCase):
    def test_sensors_equal_the_cli_flag(self):
        r = hsmc.run("setpoint", controller="se3", seed=4, airframe="hummingbird",
                     plant="rigid-body", sensors="mocap", duration=3.0)
        with tempfile.TemporaryDirectory() as d:
            cli("run", "--scenario", "setpoint", "--controller", "se3", "--seed", "4",
                "--airframe", "hummingbird", "--plant", "rigid-body", "--sensors", "mocap",
                "--duration", "3", "--out", "run.csv", cwd=d)
            header, rows = read_csv(os.path.join(d, "run.csv"))
        for name in ["x_hat", "z_hat", "phi_hat", "x", "fz"]:
            j = header.index(name)
            np.testing.assert_array_equal(r[name], [cell(row[j]) for row in rows], name)

    def test_the_suite_picks_the_imu_ekf_and_bad_names_are_refused(self):
        on_imu = hsmc.config(airframe="hummingbird", plant="rigid-body", sensors="gps")
        self.assertEqual(on_imu["estimator"]["kind"], "imu")
        with self.assertRaisesRegex(ValueError, "sensors: unknown 'lidar'"):
            hsmc.config(sensors="lidar")
        with self.assertRaisesRegex(ValueError, "rigid-body"):
            hsmc.config(sensors="mocap")


class ImuFlight(unittest.TestCase):
    def test_hover_from_samples_and_fixes(self):
        fc = hsmc.ImuFlightController("se3", airframe="hummingbird", sensors="mocap",
                                      config={"initial": {"estimate": [0, 0, 1] + [0] * 9}})
        for k in range(1, 1001):
            t = k * 0.002
            self.assertTrue(fc.push_imu(t, [0, 0, 0], [0, 0, 9.81]))
            if k % 5 == 0 and k > 10:
                self.assertTrue(fc.push_aiding("position", t - 0.02, [0, 0, 1], [1e-3] * 3))
                self.assertTrue(fc.push_aiding("attitude", t - 0.02, [1, 0, 0, 0], 5e-3))
                cmd = fc.control([0, 0, 1, 0])
        self.assertAlmostEqual(fc.estimate[2], 1.0, delta=1e-3)
        self.assertAlmostEqual(cmd["fz"], 0.5 * 9.81, delta=0.05)
        self.assertFalse(fc.push_imu(1.0, [0, 0, 0], [0, 0, 9.81]))
        self.assertFalse(fc.push_aiding("position", 0.5, [0, 0, 1], [1e-3] * 3))
        s = fc.stats
        self.assertEqual((s["imu_samples"], s["imu_refused"], s["late"]), (1000, 1, 1))
        # Fused and rejected per kind, component by component: 198 position
        # and 198 attitude fixes of 3 components each, nothing else.
        none = dict.fromkeys(["position", "velocity", "attitude", "height", "heading",
                              "fake_position"], 0)
        self.assertEqual(s["fused"], {**none, "position": 3 * 198, "attitude": 3 * 198})
        self.assertEqual(s["rejected"], none)
        self.assertEqual(s["refused"], 0)
        # The loop's own counters: 198 periods, then a non-finite reference
        # (the last finite one flown instead) and a yaw reference so far off
        # that its rotor speeds overflow (the last command applied again).
        self.assertEqual(fc.counters, {"steps": 198, "skipped_channels": 0, "gate_rejections": 0,
                                       "filter_errors": 0, "estimate_restored": 0,
                                       "invalid_dt": 0, "invalid_reference": 0,
                                       "invalid_commands": 0})
        held = fc.control([0, 0, 1, 0])
        same = fc.control([0, float("nan"), 1, 0])
        self.assertEqual(same["fz"], held["fz"])
        np.testing.assert_array_equal(same["torque"], held["torque"])
        far = fc.control([0, 0, 1, 1e308], velocity=[0, 0, 0, -1e308])
        self.assertEqual(far["fz"], held["fz"])
        np.testing.assert_array_equal(far["rotor_speed"], held["rotor_speed"])
        c = fc.counters
        self.assertEqual((c["steps"], c["invalid_reference"], c["invalid_commands"]), (201, 1, 1))
        # What no sensor gives: refused, counted per kind, the estimate finite.
        self.assertFalse(fc.push_imu(2.002, [1e308, 0, 0], [0, 0, 9.81]))
        self.assertFalse(fc.push_imu(1e300, [0, 0, 0], [0, 0, 9.81]))
        self.assertTrue(fc.push_imu(2.002, [0, 0, 0], [0, 0, 9.81]))
        self.assertFalse(fc.push_aiding("attitude", 1.99, [0, 0, 0, 0], 5e-3))
        self.assertFalse(fc.push_aiding("position", 1.99, [0, 0, 1], [1e-3, -1e-3, 1e-3]))
        self.assertFalse(fc.push_aiding("magnetometer", 1.99, [0, 0, -0.43], 0.05))
        s = fc.stats
        self.assertEqual((s["imu_samples"], s["imu_refused"], s["imu_out_of_range"],
                          s["imu_timing"], s["imu_resyncs"]), (1001, 3, 1, 1, 0))
        self.assertEqual(s["implausible"], {"position": 1, "velocity": 0, "attitude": 1,
                                            "height": 0, "heading": 1, "fake_position": 0})
        self.assertTrue(np.all(np.isfinite(fc.estimate)))
        # A fix 1 m off on every axis (1000 σ) is rejected, 3 components.
        self.assertTrue(fc.push_aiding("position", 1.995, [1, -1, 2], [1e-3] * 3))
        for k in range(1, 21):
            self.assertTrue(fc.push_imu(2.002 + 0.002 * k, [0, 0, 0], [0, 0, 9.81]))
        s = fc.stats
        self.assertEqual(s["rejected"], {**none, "position": 3})
        self.assertEqual(s["fused"], {**none, "position": 3 * 198, "attitude": 3 * 198})
        with self.assertRaisesRegex(ValueError, "kind: unknown 'lidar'"):
            fc.push_aiding("lidar", 2.0, [0], [1])
        with self.assertRaisesRegex(ValueError, "estimator"):
            hsmc.ImuFlightController("se3")

    def test_clipping_flags_reach_the_filter(self):
        # An accelerometer stuck at 9 m/s² on z in hover: flagged on z, the
        # estimate stays closer to the fixes than unflagged or flagged on x.
        def worst(clipped):
            fc = hsmc.ImuFlightController("se3", airframe="hummingbird", sensors="mocap",
                                          config={"initial": {"estimate": [0, 0, 1] + [0] * 9}})
            w = 0.0
            for k in range(1, 501):
                t = k * 0.002
                self.assertTrue(fc.push_imu(t, [0, 0, 0], [0, 0, 9.0], clipped=clipped))
                if k % 5 == 0 and k > 10:
                    fc.push_aiding("position", t - 0.02, [0, 0, 1], [1e-3] * 3)
                    fc.push_aiding("attitude", t - 0.02, [1, 0, 0, 0], 5e-3)
                w = max(w, abs(fc.estimate[2] - 1.0))
            return w
        z, none, x = worst([False, False, True]), worst([False] * 3), worst([True, False, False])
        self.assertLess(z, 0.5 * none)
        self.assertLess(z, 0.5 * x)
        with self.assertRaisesRegex(ValueError, "clipped: needs 3 values"):
            hsmc.ImuFlightController("se3", sensors="mocap").push_imu(0.1, [0] * 3, [0] * 3,
                                                                      clipped=[True])


if __name__ == "__main__":
    unittest.main()
