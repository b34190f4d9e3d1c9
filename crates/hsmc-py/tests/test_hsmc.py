"""Tests of the Python bindings against the CLI (HSMC_BIN: the hsmc binary).

Run: HSMC_BIN=target/release/hsmc python -m unittest discover crates/hsmc-py/tests
"""

import math
import os
import subprocess
import sys
import tempfile
import time
import unittest

import numpy as np

import hsmc

from cli_files import BIN, cell, cli, read_csv


def same(a, b):
    return a == b or (math.isnan(a) and math.isnan(b))


class RunMatchesTheCli(unittest.TestCase):
    def test_every_column_equals_the_csv_to_the_last_digit(self):
        with tempfile.TemporaryDirectory() as d:
            # The rigid body's own columns (quaternion, rotors, airspeed)
            # come last, in Python as in the CSV.
            for scenario, controller, plant in [("square", "chsmc", "paper"), ("setpoint", "pid", "paper"),
                                                ("2", "sosmc", "paper"), ("square", "se3", "rigid-body")]:
                cli("run", "--scenario", scenario, "--controller", controller, "--plant", plant,
                    "--seed", "5", "--out", "run.csv", "--metrics", "m.json", cwd=d)
                header, rows = read_csv(os.path.join(d, "run.csv"))
                r = hsmc.run(scenario, controller, seed=5, plant=plant)
                self.assertEqual(header, hsmc.columns(plant))
                self.assertEqual("qw" in header, plant == "rigid-body")
                for j, name in enumerate(header):
                    col = r[name]
                    self.assertEqual(col.dtype, np.float64)
                    self.assertEqual(len(col), len(rows), name)
                    for i in range(len(rows)):
                        want = cell(rows[i][j])
                        self.assertTrue(same(float(col[i]), want),
                                        f"{scenario} {controller} {name}[{i}]: {col[i]!r} vs {want!r}")
                import json
                with open(os.path.join(d, "m.json")) as f:
                    report = json.load(f)
                self.assertEqual(r["metrics"], report["metrics"])
                self.assertIsNone(r["diverged"])

    def test_compare_runs_every_controller_as_run_does(self):
        c = hsmc.compare("setpoint", seed=2)
        self.assertEqual(sorted(c), sorted(hsmc.PAPER_VEHICLE_CONTROLLERS))
        self.assertEqual(set(hsmc.CONTROLLERS) - set(c), {"mellinger", "cf-pid", "indi", "px4"})
        one = hsmc.run("setpoint", "ihsmc", seed=2)
        np.testing.assert_array_equal(c["ihsmc"]["x"], one["x"])


class MontecarloMatchesTheCli(unittest.TestCase):
    def test_batch_equals_hsmc_montecarlo(self):
        with tempfile.TemporaryDirectory() as d:
            cli("montecarlo", "--scenario", "trajectory", "--controller", "ahsmc", "--runs", "8",
                "--seed", "40", "--perturb", "mass=0.1", "--out", "mc.csv", cwd=d)
            header, rows = read_csv(os.path.join(d, "mc.csv"))
        mc = hsmc.montecarlo("trajectory", "ahsmc", runs=8, seed=40, perturb="mass=0.1", jobs=2)
        rows.sort(key=lambda r: int(r[header.index("index")]))
        for name, col in mc.items():
            j = header.index(name)
            for i, row in enumerate(rows):
                if name == "diverged":
                    self.assertEqual(bool(col[i]), row[j] == "true", name)
                else:
                    self.assertTrue(same(float(col[i]), cell(row[j])), f"{name}[{i}]: {col[i]} vs {row[j]}")

    def test_parts_of_a_batch_concatenate_to_the_batch(self):
        # A batch cut where a SIMD lane group and a 256-run chunk do not
        # end: the parts, in order, are the whole batch bit for bit.
        whole = hsmc.montecarlo("setpoint", "ihsmc", runs=11, seed=7, perturb="mass=0.2,inertia=0.3", jobs=2)
        a = hsmc.montecarlo("setpoint", "ihsmc", runs=5, seed=7, perturb="mass=0.2,inertia=0.3", jobs=1)
        b = hsmc.montecarlo("setpoint", "ihsmc", runs=6, seed=7, perturb="mass=0.2,inertia=0.3",
                            config="[simulation]\n", start=5)
        self.assertEqual(list(b["index"]), list(range(5, 11)))
        self.assertEqual(list(b["seed"]), list(range(12, 18)))
        for name, col in whole.items():
            np.testing.assert_array_equal(np.concatenate([a[name], b[name]]), col, err_msg=name)
        with self.assertRaisesRegex(ValueError, "start: .* passes the largest batch"):
            hsmc.montecarlo("setpoint", "pid", runs=2, start=hsmc.MAX_RUNS - 1)
        with self.assertRaisesRegex(ValueError, "start: must be in"):
            hsmc.montecarlo("setpoint", "pid", runs=2, start=-1)

    def test_the_gil_is_released_while_the_batch_runs(self):
        import threading

        stamps = []
        done = threading.Event()

        def count():
            while not done.is_set():
                stamps.append(time.perf_counter())
                time.sleep(0.001)

        t = threading.Thread(target=count)
        t.start()
        try:
            t0 = time.perf_counter()
            hsmc.montecarlo("square", "pid", runs=8, seed=1, jobs=1)
            t1 = time.perf_counter()
        finally:
            done.set()
            t.join()
        # Released, the other thread keeps running through the batch; held,
        # it stands still from t0 to t1 (~0.15 s).
        middle = [s for s in stamps if t0 + 0.25 * (t1 - t0) < s < t0 + 0.75 * (t1 - t0)]
        self.assertGreater(t1 - t0, 0.05)
        self.assertGreater(len(middle), 5, f"{len(middle)} ticks in the middle of {t1 - t0:.2f} s")

    def test_one_thread_and_all_cores_agree(self):
        a = hsmc.montecarlo("square", "pid", runs=4, seed=3, jobs=1)
        b = hsmc.montecarlo("square", "pid", runs=4, seed=3)
        np.testing.assert_array_equal(a["rmse_x"], b["rmse_x"])


class BadInput(unittest.TestCase):
    def test_errors_are_value_errors_with_one_line_messages(self):
        cases = [
            (lambda: hsmc.run("circle", "pid"), "scenario: unknown 'circle'"),
            (lambda: hsmc.run("square", "lqr"), "controller: unknown 'lqr'"),
            (lambda: hsmc.run("square", "pid", preset="fast"), "preset: unknown 'fast'"),
            (lambda: hsmc.montecarlo("square", "pid", runs=0), "runs: must be"),
            (lambda: hsmc.montecarlo("square", "pid", runs=2, jobs=0), "jobs: must be"),
            (lambda: hsmc.FlightController("pid", precision="f16"), "precision: unknown 'f16'"),
            (lambda: hsmc.FlightController("pid").step(np.zeros(3), [0, 0, 1, 0], 0.01), "y: needs 12 values"),
            # The CLI's caps and seed rule hold here too.
            (lambda: hsmc.montecarlo("square", "pid", runs=10**8), "runs: must be in 1..=10000000"),
            (lambda: hsmc.montecarlo("square", "pid", runs=3, seed=2**64 - 1), "passes the largest seed"),
            # A wrong shape is named (numpy's message names no argument).
            (
                lambda: hsmc.FlightController("pid").step(np.zeros((3, 4)), [0, 0, 1, 0], 0.01),
                "y: needs 12 values in one dimension (got shape (3, 4))",
            ),
            (lambda: hsmc.run("square", "pid", seed=-1), "seed: must be in 0..=18446744073709551615 (got -1)"),
            (lambda: hsmc.run("square", "pid", duration=-2.0), "duration: config field simulation.durations.square: must be > 0"),
            (lambda: hsmc.run("square", "pid", faults="storm"), "faults: unknown fault 'storm'"),
            (lambda: hsmc.run("square", "pid", perturb="mass=2"), "perturb: mass=2: the fraction must be in [0, 1)"),
            (lambda: hsmc.run("square", "pid", on_divergence="stop"), "on_divergence: must be"),
            (lambda: hsmc.run("square", "pid", config="[vehicle]\nmass = -1.0\n"), "vehicle.mass"),
            (lambda: hsmc.run("square", "pid", config={"vehicle": {"mas": 2.0}}), "mas"),
            (lambda: hsmc.run("square", "pid", config="no-such-file.toml"), "no-such-file.toml"),
            (lambda: hsmc.montecarlo("square", "pid", runs=2, perturb="mass=0.1", faults="mismatch"),
             "perturb: the fault row 'mismatch' perturbs the plant already"),
            (lambda: hsmc.compare("square", controllers=["pid", "lqr"]), "controller: unknown 'lqr'"),
            (lambda: hsmc.reference("square", np.nan), "t: must be finite"),
            (lambda: hsmc.FlightController("pid", preset="paper"),
             "preset: 'paper' has the published loop order"),
            (lambda: hsmc.Plant(faults="mismatch"), "faults: 'mismatch' draws the plant per seed"),
            (lambda: hsmc.Plant().step([1e308, 1e308, 1e308, 1e308]), "diverged"),
            (lambda: hsmc.Plant().step([np.nan, 0, 0, 0]), "cmd: thrust and torques must be finite"),
        ]
        for f, want in cases:
            with self.assertRaises(ValueError, msg=want) as e:
                f()
            msg = str(e.exception)
            self.assertIn(want, msg)
            self.assertNotIn("\n", msg)

    def test_ctrl_c_stops_a_long_batch(self):
        # 10^6 runs take over an hour; SIGINT ends the batch within a chunk.
        # (SIGINT's handler installed: a background child inherits it ignored.)
        code = ("import hsmc, signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
                "hsmc.montecarlo('setpoint', 'pid', runs=10**6, jobs=1)")
        p = subprocess.Popen(
            [sys.executable, "-c", code],
            stderr=subprocess.PIPE,
            text=True,
        )
        time.sleep(1.5)
        start = time.monotonic()
        p.send_signal(2)
        _, err = p.communicate(timeout=60)
        self.assertLess(time.monotonic() - start, 30)
        self.assertIn("KeyboardInterrupt", err)
        self.assertNotEqual(p.returncode, 0)

    def test_a_bad_config_file_names_the_field(self):
        with tempfile.TemporaryDirectory() as d:
            p = os.path.join(d, "bad.toml")
            with open(p, "w") as f:
                f.write("[vehicle]\nmass = -1.0\n")
            with self.assertRaises(ValueError) as e:
                hsmc.run("square", "pid", config=p)
            self.assertIn("vehicle.mass", str(e.exception))


class FlightControllerInAPythonLoop(unittest.TestCase):
    """A plant written in Python (vertical axis only, with the simulator's
    mass and drag): the flight controller lifts it to 1 m."""

    def fly(self, precision):
        fc = hsmc.FlightController("pid", precision=precision)
        m, g, kd, ts = 1.96, 9.81, 0.0006354, 0.01
        z = zd = 0.0
        for _ in range(800):
            y = np.zeros(12)
            y[2], y[8] = z, zd
            cmd = fc.step(y, [0.0, 0.0, 1.0, 0.0], ts)
            zdd = (cmd["fz"] - kd * zd) / m - g
            z, zd = z + zd * ts + 0.5 * zdd * ts * ts, zd + zdd * ts
        return z, fc

    def test_lifts_to_one_metre_in_f64_and_f32(self):
        for precision in ["f64", "f32"]:
            z, fc = self.fly(precision)
            self.assertAlmostEqual(z, 1.0, delta=0.05, msg=precision)
            self.assertEqual(fc.counters["steps"], 800)
            self.assertEqual(fc.update_status, "updated")

    def test_a_nan_measurement_is_skipped_and_counted(self):
        fc = hsmc.FlightController("ahsmc")
        y = np.zeros(12)
        y[0] = np.nan
        cmd = fc.step(y, [0.0, 0.0, 1.0, 0.0], 0.01)
        self.assertTrue(cmd["measurement_rejected"])
        self.assertEqual(fc.counters["skipped_channels"], 1)
        self.assertTrue(np.all(np.isfinite(fc.estimate)))
        self.assertTrue(np.isfinite(cmd["fz"]))
        fc.reset()
        self.assertEqual(fc.counters["steps"], 0)


class WrongTypes(unittest.TestCase):
    def test_a_wrong_type_is_a_type_error_naming_the_argument(self):
        cases = [
            (lambda: hsmc.run("square", "pid", seed="1"), "seed: expected an integer (got str)"),
            (lambda: hsmc.run("square", "pid", seed=1.5), "seed: expected an integer (got float)"),
            (lambda: hsmc.run("square", 3), "controller: expected a string (got int)"),
            (lambda: hsmc.run("square", "pid", config=42), "config: expected a path, a TOML string or a dict"),
            (lambda: hsmc.run("square", "pid", duration="5"), "duration: expected a number"),
            (lambda: hsmc.montecarlo("square", "pid", runs=2, progress=3), "progress: expected a tqdm bar"),
            (lambda: hsmc.FlightController("pid").step(np.array(["a"] * 12), [0, 0, 1, 0], 0.01),
             "y: expected 12 numbers (got <U1)"),
            (lambda: hsmc.reference("square", "now"), "t: expected a number"),
        ]
        for f, want in cases:
            with self.assertRaises(TypeError) as e:
                f()
            self.assertIn(want, str(e.exception))
            self.assertNotIn("\n", str(e.exception))


class StepController(unittest.TestCase):
    """hsmc.Controller: one controller alone, true state in."""

    HOVER = [0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0]

    def test_every_controller_hovers_level_on_the_crazyflie(self):
        weight = 0.03 * 9.81
        below = list(self.HOVER)
        below[2] = 0.5
        for name in hsmc.CONTROLLERS:
            c = hsmc.Controller(name, airframe="crazyflie")
            # INDI's thrust is incremental from zero: a second below the
            # set point first, as a take-off.
            for k in range(100):
                c.control(k * c.ts, below, {"pos": [0, 0, 1]})
            out = c.control(1.0, self.HOVER, {"pos": [0, 0, 1]})
            self.assertTrue(0 < out["thrust"] < 2 * weight, (name, out))
            self.assertLess(np.abs(out["torque"]).max(), 1e-4, (name, out))

    def test_it_is_the_flight_loops_controller(self):
        """The same law as the simulator's: at a tilted state SE3's moment
        is Lee et al.'s by hand (hsmc-core's tests check the rest)."""
        c = hsmc.Controller("se3", config='gains = "paper"')
        out = c.control(0.0, [0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0], {})
        g = 9.81
        n = math.hypot(6.5, g)
        inertia_x = hsmc.config()["vehicle"]["inertia"][0]
        self.assertAlmostEqual(out["torque"][0], inertia_x * 544.0 * 6.5 / n, places=12)
        self.assertAlmostEqual(out["thrust"], hsmc.config()["vehicle"]["mass"] * g, places=12)

    def test_bad_input_names_the_argument(self):
        c = hsmc.Controller("mellinger", airframe="crazyflie")
        bad = list(self.HOVER)
        bad[11] = float("nan")
        with self.assertRaisesRegex(ValueError, "^state: element 11 is not finite"):
            c.control(0.0, bad, {})
        with self.assertRaisesRegex(ValueError, "^state: needs 13 values"):
            c.control(0.0, self.HOVER[:12], {})
        with self.assertRaisesRegex(ValueError, "unit norm"):
            c.control(0.0, [0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 0, 0, 0], {})
        with self.assertRaisesRegex(ValueError, "^reference: unknown key 'position'"):
            c.control(0.0, self.HOVER, {"position": [0, 0, 1]})
        with self.assertRaisesRegex(ValueError, "^reference pos: needs 3 values"):
            c.control(0.0, self.HOVER, {"pos": [0, 0]})
        with self.assertRaisesRegex(TypeError, "^reference yaw: expected a number"):
            c.control(0.0, self.HOVER, {"yaw": "north"})
        with self.assertRaisesRegex(TypeError, "^reference: expected a dict"):
            c.control(0.0, self.HOVER, [0, 0, 1])
        c.control(1.0, self.HOVER, {})
        with self.assertRaisesRegex(ValueError, "^t: 0.5 is before the last call"):
            c.control(0.5, self.HOVER, {})
        c.reset()
        c.control(0.5, self.HOVER, {})
        with self.assertRaisesRegex(ValueError, "^controller: unknown 'lqr'"):
            hsmc.Controller("lqr")
        with self.assertRaisesRegex(ValueError, "^airframe"):
            hsmc.Controller("px4", airframe="x500")


if __name__ == "__main__":
    unittest.main()
