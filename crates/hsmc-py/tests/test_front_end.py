"""Tests of the Python front end's own features: configurations as paths,
TOML text and dicts; faults, perturb and duration as the CLI's flags; the
run result, divergence, progress and Ctrl-C; the reference, the plant and
the flight controller's extras; docstrings and `python -m hsmc`.

Run: HSMC_BIN=target/release/hsmc python -m unittest discover crates/hsmc-py/tests
"""

import csv
import ctypes
import doctest
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
import unittest
import warnings

import numpy as np

import hsmc

from cli_files import BIN, cell, cli, read_csv

TOML = "[vehicle]\nmass = 2.2\n\n[controllers.ahsmc]\nk = 0.5\n"
DICT = {"vehicle": {"mass": 2.2}, "controllers": {"ahsmc": {"k": 0.5}}}


def column(rows, header, name):
    j = header.index(name)
    return np.array([cell(r[j]) for r in rows])


def same_run(test, a, b):
    test.assertEqual(list(a), list(b))
    for name in a:
        test.assertEqual(a[name].tobytes(), b[name].tobytes(), name)
    test.assertEqual(a.metrics, b.metrics)


class Configurations(unittest.TestCase):
    def test_a_path_toml_text_and_a_dict_give_the_same_run_bit_for_bit(self):
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "c.toml")
            with open(path, "w") as f:
                f.write(TOML)
            import pathlib

            runs = [hsmc.run("square", "ahsmc", seed=4, config=c)
                    for c in [path, pathlib.Path(path), TOML, DICT]]
            cli("run", "--scenario", "square", "--controller", "ahsmc", "--seed", "4",
                "--config", path, "--out", "r.csv", cwd=d)
            header, rows = read_csv(os.path.join(d, "r.csv"))
        for r in runs[1:]:
            same_run(self, runs[0], r)
        np.testing.assert_array_equal(runs[0]["x"], column(rows, header, "x"))
        # The setting took effect: not the default run.
        self.assertNotEqual(runs[0]["x"].tobytes(), hsmc.run("square", "ahsmc", seed=4)["x"].tobytes())

    def test_config_returns_the_resolved_configuration(self):
        c = hsmc.config(config=DICT)
        self.assertEqual(c["vehicle"]["mass"], 2.2)
        self.assertEqual(c["controllers"]["ahsmc"]["k"], 0.5)
        self.assertEqual(hsmc.config(config=TOML), c)
        self.assertEqual(hsmc.config()["vehicle"]["mass"], 1.96)
        wind = hsmc.config(faults="wind")
        self.assertEqual(wind["plant"]["drag"], [0.3, 0.3, 0.3])
        self.assertEqual(wind["faults"][0]["kind"], "wind")
        self.assertEqual(hsmc.config(duration=7.5, scenario="setpoint")["simulation"]["durations"]["setpoint"], 7.5)
        # The paper preset's per-controller settings apply when one is named.
        self.assertNotEqual(hsmc.config("paper", controller="pid", scenario="square")["ekf"],
                            hsmc.config("paper")["ekf"])

    def test_a_dict_takes_numpy_values(self):
        a = hsmc.run("setpoint", "pid", config={"vehicle": {"mass": np.float64(2.2)}})
        b = hsmc.run("setpoint", "pid", config={"vehicle": {"mass": 2.2}})
        same_run(self, a, b)


class FlagsOfTheCli(unittest.TestCase):
    def test_faults_perturb_and_duration_equal_the_cli_flags(self):
        cases = [
            (dict(faults="gust"), ["--fault", "gust"]),
            (dict(faults=["dropout", "bias"]), ["--fault", "dropout,bias"]),
            (dict(perturb="mass=0.2,drag=0.5"), ["--perturb", "mass=0.2,drag=0.5"]),
            (dict(faults="mismatch"), ["--fault", "mismatch"]),
            (dict(duration=12.5), ["--duration", "12.5"]),
            (dict(plant="rigid-body"), ["--plant", "rigid-body"]),
            (dict(airframe="hummingbird", plant="rigid-body"),
             ["--airframe", "hummingbird", "--plant", "rigid-body"]),
        ]
        with tempfile.TemporaryDirectory() as d:
            for kw, flags in cases:
                cli("run", "--scenario", "square", "--controller", "chsmc", "--seed", "9",
                    "--out", "r.csv", *flags, cwd=d)
                header, rows = read_csv(os.path.join(d, "r.csv"))
                r = hsmc.run("square", "chsmc", seed=9, **kw)
                for name in ["t", "x", "y", "z", "fz", "nis"]:
                    np.testing.assert_array_equal(r[name], column(rows, header, name), f"{kw} {name}")
        self.assertEqual(hsmc.run("square", "pid", duration=12.5)["t"][-1], 12.5)
        cf = hsmc.config(airframe="crazyflie", plant="rigid-body")
        self.assertEqual((cf["vehicle"]["mass"], cf["rotors"]["layout"]), (0.03, "x"))
        for kw, needle in [(dict(airframe="x500"), "airframe: unknown 'x500'"),
                           (dict(plant="euler"), "plant: unknown 'euler'")]:
            with self.assertRaisesRegex(ValueError, needle):
                hsmc.run("square", "pid", **kw)

    def test_every_fault_suite_row_is_reproduced_by_run_and_by_a_config_file(self):
        with tempfile.TemporaryDirectory() as d:
            cli("faults", "--scenario", "square", "--controller", "ahsmc", "--runs", "1",
                "--seed", "2", "--out-dir", ".", cwd=d)
            with open(os.path.join(d, "faults_square.csv"), newline="") as f:
                suite = {r["fault"]: float(r["median_rmse"]) for r in csv.DictReader(f)}
            # The paper measurement's suite, then the onboard sensors' rows:
            # the IMU's, then each aiding sensor's in the sensor table's order.
            onboard = ["gyro_bias", "accel_saturation", "mocap_dropout", "gps_glitch"]
            self.assertEqual(hsmc.FAULT_ROWS[-4:], onboard)
            self.assertEqual(sorted(suite), sorted(hsmc.FAULT_ROWS[:-4]))
            with self.assertRaisesRegex(ValueError, "gyro_bias.*IMU EKF"):
                hsmc.run("square", "ahsmc", faults="gyro_bias")
            for row in hsmc.FAULT_ROWS[:-4]:
                r = hsmc.run("square", "ahsmc", seed=2, faults=row, on_divergence="ignore")
                rmse = math.sqrt(sum(r.metrics[a]["rmse"] ** 2 for a in "xyz"))
                if math.isnan(suite[row]):
                    self.assertIsNotNone(r.diverged, row)  # the suite's RMSE of a diverged run
                else:
                    self.assertAlmostEqual(rmse, suite[row], delta=1e-12 * suite[row], msg=row)
                # The printed configuration flies the same run from a file.
                toml = cli("config", "--print", "--fault", row, cwd=d)
                perturb = "mass=0.3,inertia=0.3,drag=0.3" if row == "mismatch" else None
                same_run(self, r, hsmc.run("square", "ahsmc", seed=2, config=toml, perturb=perturb,
                                           on_divergence="ignore"))


class Results(unittest.TestCase):
    def test_the_dataframe_has_the_csv_columns_and_flags_as_bool(self):
        import pandas as pd

        r = hsmc.run("setpoint", "pid", seed=3)
        with tempfile.TemporaryDirectory() as d:
            cli("run", "--scenario", "setpoint", "--controller", "pid", "--seed", "3", "--out", "r.csv", cwd=d)
            header, rows = read_csv(os.path.join(d, "r.csv"))
        self.assertEqual(list(pd.DataFrame(r).columns), header)
        df = r.to_pandas()
        self.assertEqual(list(df.columns), header)
        self.assertEqual(len(df), len(rows))
        self.assertEqual(df["thrust_clamped"].dtype, bool)
        self.assertEqual(df["rotor_saturated"].dtype, bool)
        self.assertEqual(df["ekf_update"].dtype, np.int8)
        self.assertTrue(df["thrust_clamped"].any(), "the 12 m step clamps the thrust")
        np.testing.assert_array_equal(df["thrust_clamped"].to_numpy(),
                                      column(rows, header, "thrust_clamped") == 1)
        np.testing.assert_array_equal(df["z"].to_numpy(), column(rows, header, "z"))
        # The old dict's keys still index.
        self.assertIs(r["metrics"], r.metrics)
        self.assertEqual((r["controller"], r["scenario"], r["seed"], r["diverged"]), ("pid", "setpoint", 3, None))
        mc = pd.DataFrame(hsmc.montecarlo("square", "pid", runs=3))
        self.assertEqual(mc["diverged"].dtype, bool)

    def test_a_divergence_warns_with_the_cli_message_or_raises(self):
        tight = {"divergence": {"max_position": 0.5}}
        with tempfile.TemporaryDirectory() as d:
            with open(os.path.join(d, "t.toml"), "w") as f:
                f.write("[divergence]\nmax_position = 0.5\n")
            p = subprocess.run([BIN, "run", "--scenario", "setpoint", "--controller", "pid",
                                "--config", "t.toml"], cwd=d, capture_output=True, text=True)
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            r = hsmc.run("setpoint", "pid", config=tight)
        self.assertEqual(len(w), 1)
        self.assertIs(w[0].category, hsmc.DivergenceWarning)
        self.assertIsNotNone(r.diverged)
        self.assertIn(f"pid on setpoint: {r.diverged}", str(w[0].message))
        self.assertNotEqual(p.returncode, 0)
        self.assertIn(f"error: pid on setpoint: {r.diverged}", p.stderr)
        self.assertLess(len(r["t"]), 1501)
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            hsmc.run("setpoint", "pid", config=tight, on_divergence="ignore")
        self.assertEqual(w, [])
        with self.assertRaises(hsmc.DivergenceError) as e:
            hsmc.run("setpoint", "pid", config=tight, on_divergence="raise")
        self.assertEqual(e.exception.result.diverged, r.diverged)


class Batches(unittest.TestCase):
    def test_progress_counts_every_run_for_a_bar_or_a_callable(self):
        class Bar:
            n = 0

            def update(self, k):
                self.n += k

        bar, calls = Bar(), []
        a = hsmc.montecarlo("setpoint", "pid", runs=300, jobs=2, progress=bar)
        b = hsmc.montecarlo("setpoint", "pid", runs=300, jobs=2, progress=lambda done, total: calls.append((done, total)))
        self.assertEqual(bar.n, 300)
        self.assertEqual(calls, [(256, 300), (300, 300)])
        np.testing.assert_array_equal(a["rmse_x"], b["rmse_x"])

    def test_ctrl_c_stops_a_batch_within_one_chunk(self):
        # The child reports each finished chunk; SIGINT after the first one
        # lets at most the chunk under way finish.
        # A child started in the background inherits SIGINT ignored, and
        # Python then installs no KeyboardInterrupt handler: install it.
        code = ("import hsmc, signal\n"
                "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
                "def tick(done, total): print(done, flush=True)\n"
                "hsmc.montecarlo('setpoint', 'pid', runs=10**6, jobs=1, progress=tick)\n")
        p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        first = p.stdout.readline()
        self.assertEqual(first.strip(), "256")
        p.send_signal(2)
        out, err = p.communicate(timeout=120)
        self.assertIn("KeyboardInterrupt", err)
        self.assertNotEqual(p.returncode, 0)
        self.assertLessEqual(len(out.split()), 1, f"chunks after SIGINT: {out.split()}")


    def test_ctrl_c_stops_every_long_study_within_a_second(self):
        # One child runs each long call in turn, printing its name first;
        # SIGINT half a second into each must raise KeyboardInterrupt (never
        # a PanicException) within a second, and the next call starts.
        calls = {
            "leaderboard": "hsmc.leaderboard(runs=1000, scenarios='setpoint', jobs=1)",
            "faults": "hsmc.faults('setpoint', runs=10000, jobs=1)",
            "evaluate": "hsmc.evaluate('pid', {}, seeds=range(10000), jobs=1)",
            "tune": "hsmc.tune('pid', budget=100000, seeds=range(100), jobs=1)",
        }
        code = "import hsmc, signal, time\n"
        code += "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        for name, call in calls.items():
            code += (f"print('{name}', flush=True)\ntry:\n    {call}\n"
                     f"    print('finished', flush=True)\nexcept KeyboardInterrupt:\n"
                     f"    print('interrupted', flush=True)\n")
        p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, text=True)
        try:
            for name in calls:
                self.assertEqual(p.stdout.readline().strip(), name)
                time.sleep(0.5)
                p.send_signal(signal.SIGINT)
                sent = time.monotonic()
                self.assertEqual(p.stdout.readline().strip(), "interrupted", name)
                self.assertLess(time.monotonic() - sent, 1.0, name)
            _, err = p.communicate(timeout=60)
        finally:
            p.kill()
        self.assertEqual(p.returncode, 0, err)
        self.assertNotIn("PanicException", err)
        self.assertNotIn("panicked", err)


class ReferenceAndPlant(unittest.TestCase):
    def test_the_derivatives_are_those_of_the_position(self):
        h = 1e-4
        for scenario in ["trajectory", "square"]:
            t = np.linspace(0.3, 55.0, 97) + 0.0123
            r = hsmc.reference(scenario, t)
            lo, hi = hsmc.reference(scenario, t - h), hsmc.reference(scenario, t + h)
            for d, f, yd, yf in [("velocity", "position", "yaw_rate", "yaw"),
                                 ("acceleration", "velocity", "yaw_acceleration", "yaw_rate"),
                                 ("jerk", "acceleration", "yaw_jerk", "yaw_acceleration")]:
                fd = (hi[f] - lo[f]) / (2 * h)
                np.testing.assert_allclose(r[d], fd, atol=1e-5, err_msg=f"{scenario} {d}")
                np.testing.assert_allclose(r[yd], (hi[yf] - lo[yf]) / (2 * h), atol=1e-5)
        # An array of times gives the rows of the scalar calls.
        many = hsmc.reference("trajectory", t)
        np.testing.assert_array_equal(many["yaw"], np.full(len(t), 0.5))
        for key in ["position", "velocity", "jerk", "yaw_rate"]:
            np.testing.assert_array_equal(many[key][7], hsmc.reference("trajectory", t[7])[key])
        traj = hsmc.reference("trajectory", 2.5)
        np.testing.assert_allclose(traj["position"], [math.sin(math.pi / 2), -1 + math.cos(math.pi / 2), 1.25])
        self.assertEqual(traj["yaw"], 0.5)
        self.assertGreater(np.abs(hsmc.reference("trajectory", t)["jerk"]).max(), 0.2)

    def test_the_plant_equals_the_c_plant_bit_for_bit(self):
        # The C library the Rust tests built beside the CLI (cargo test
        # leaves it in deps/).
        here = os.path.dirname(os.path.abspath(BIN))
        found = [p for p in (os.path.join(here, "libhsmc_ffi.so"), os.path.join(here, "deps", "libhsmc_ffi.so"))
                 if os.path.exists(p)]
        self.assertTrue(found, f"no libhsmc_ffi.so in {here} or {here}/deps")
        lib = ctypes.CDLL(found[0])

        class Cmd(ctypes.Structure):
            _fields_ = [("fz", ctypes.c_double), ("torque", ctypes.c_double * 3),
                        ("rotor_speed", ctypes.c_double * 4), ("saturated", ctypes.c_bool),
                        ("measurement_rejected", ctypes.c_bool)]

        toml = b"[plant]\nmass = 2.1\n[noise]\nforce_std = [0.01, 0.01, 0.01]\n"
        cp = ctypes.c_void_p()
        self.assertEqual(lib.hsmc_plant_new(toml, ctypes.c_uint64(7), ctypes.byref(cp)), 0)
        plant = hsmc.Plant(config=toml.decode(), seed=7)
        fc = hsmc.FlightController("ahsmc")
        y_c, x_c = (ctypes.c_double * 12)(), (ctypes.c_double * 12)()
        try:
            for _ in range(400):
                y = plant.measure()
                lib.hsmc_plant_measure(cp, y_c)
                self.assertEqual(y.tobytes(), np.array(y_c).tobytes())
                cmd = fc.step(y, [1.0, -1.0, 2.0, 0.3], plant.ts)
                plant.step(cmd)
                c = Cmd(cmd["fz"], (ctypes.c_double * 3)(*cmd["torque"]))
                self.assertEqual(lib.hsmc_plant_step(cp, ctypes.byref(c)), 0)
                lib.hsmc_plant_state(cp, x_c)
                self.assertEqual(plant.state.tobytes(), np.array(x_c).tobytes())
        finally:
            lib.hsmc_plant_free(cp)
        self.assertGreater(plant.state[2], 0.3, "the loop climbs towards z = 2 m")


    def test_a_python_loop_of_plant_and_flight_controller_is_hsmc_run(self):
        # The second case's plant differs from the model ([plant] keys);
        # the third is the rigid body ([plant] model).
        mismatch = {"plant": {"mass": 2.1, "drag": [0.3, 0.3, 0.3]}}
        rigid = {"plant": {"model": "rigid-body"}}
        for controller, scenario, config in [("pid", "trajectory", None), ("ahsmc", "square", mismatch),
                                             ("chsmc", "square", rigid)]:
            plant, fc = hsmc.Plant(seed=3, config=config), hsmc.FlightController(controller)
            x, fz = [plant.state.copy()], []
            for k in range(800):
                r = hsmc.reference(scenario, k * plant.ts)
                cmd = fc.step(plant.measure(), [*r["position"], r["yaw"]], plant.ts,
                              velocity=[*r["velocity"], r["yaw_rate"]],
                              acceleration=[*r["acceleration"], r["yaw_acceleration"]],
                              jerk=[*r["jerk"], r["yaw_jerk"]])
                plant.step(cmd)
                x.append(plant.state.copy())
                fz.append(cmd["fz"])
            run = hsmc.run(scenario, controller, seed=3, duration=8.0, config=config)
            x = np.array(x)
            for i, name in enumerate(["x", "y", "z", "phi", "theta", "psi"]):
                np.testing.assert_array_equal(x[:, i], run[name], f"{controller} {name}")
            np.testing.assert_array_equal(fz, run["fz"][:-1])


class FlightControllerExtras(unittest.TestCase):
    def test_any_array_like_gives_the_same_command(self):
        y = np.linspace(-0.1, 0.1, 12)
        forms = [y, list(y), tuple(y), np.repeat(y, 2)[::2], y.reshape(12, 1)[:, 0]]
        cmds = []
        for form in forms:
            fc = hsmc.FlightController("chsmc")
            cmds.append(fc.step(form, (0, 0, 1, 0), 0.01))
        for c in cmds[1:]:
            self.assertEqual(c["fz"], cmds[0]["fz"])
        y32 = y.astype(np.float32)
        self.assertEqual(hsmc.FlightController("chsmc").step(y32, [0, 0, 1, 0], 0.01)["fz"],
                         hsmc.FlightController("chsmc").step(y32.astype(np.float64), [0, 0, 1, 0], 0.01)["fz"])

    def test_last_step_exposes_surfaces_lyapunov_nis_and_actuators(self):
        fc = hsmc.FlightController("ahsmc")
        y = np.zeros(12)
        fc.step(y, [0.5, 0, 1, 0], 0.01)
        s = fc.last_step
        self.assertEqual(len(s["surfaces"]), 5)
        self.assertEqual(s["top_surface"], s["surfaces"][-1])
        self.assertAlmostEqual(s["lyapunov"], 0.5 * s["top_surface"] ** 2)
        self.assertGreaterEqual(s["nis"], 0.0)
        p = fc.covariance
        self.assertEqual(p.shape, (12, 12))
        np.testing.assert_array_equal(p, p.T)
        self.assertTrue(np.all(np.linalg.eigvalsh(p) > 0))
        pid = hsmc.FlightController("pid")
        pid.step(y, [0, 0, 1, 0], 0.01)
        self.assertIsNone(pid.last_step["lyapunov"])
        self.assertEqual((pid.controller, pid.precision), ("pid", "f64"))


class Docs(unittest.TestCase):
    def test_every_public_name_has_a_docstring_and_the_examples_run(self):
        for name in hsmc.__all__:
            obj = getattr(hsmc, name)
            if callable(obj):
                self.assertTrue(obj.__doc__ and len(obj.__doc__) > 40, name)
        for name in ["run", "compare", "montecarlo", "reference", "config", "FlightController", "Plant", "RigidBody"]:
            self.assertIn("Examples", getattr(hsmc, name).__doc__, name)
        self.assertIn("Parameters", hsmc.run.__doc__)
        self.assertIn("Returns", hsmc.montecarlo.__doc__)
        self.assertIn("FlightController", hsmc.__doc__)
        from hsmc import _loop, _rigid, _run

        for module in [_run, _loop, _rigid]:
            res = doctest.testmod(module, extraglobs={"hsmc": hsmc, "np": np}, optionflags=doctest.ELLIPSIS,
                                  verbose=False)
            self.assertGreater(res.attempted, 3, module.__name__)
            self.assertEqual(res.failed, 0, module.__name__)

    def test_python_m_hsmc_prints_the_cli_numbers(self):
        out = subprocess.run([sys.executable, "-m", "hsmc", "compare", "--scenario", "setpoint"],
                             capture_output=True, text=True, check=True).stdout
        r = hsmc.run("setpoint", "ahsmc")
        self.assertIn(f"| ahsmc | {r.metrics['x']['rmse']:.4f} |", out)
        bad = subprocess.run([sys.executable, "-m", "hsmc", "run", "--scenario", "circle", "--controller", "pid"],
                             capture_output=True, text=True)
        self.assertEqual(bad.returncode, 2)
        self.assertEqual(bad.stderr.strip(), "error: scenario: unknown 'circle' (setpoint, trajectory, square, 1, 2, 3, step, figure-eight, gust-hover, custom)")


if __name__ == "__main__":
    unittest.main()
