"""hsmc.RigidBody against RotorPy's Multirotor (installed from the package
index by scripts/test.sh, without its dependencies beyond numpy and scipy):
the same state derivative on both of RotorPy's airframes, with and without
aerodynamics, and the argument checks."""

import unittest

import numpy as np

import hsmc

from rotorpy.vehicles.crazyflie_params import quad_params as crazyflie
from rotorpy.vehicles.hummingbird_params import quad_params as hummingbird
from rotorpy.vehicles.multirotor import Multirotor


def random_state(rng, body):
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    w = body.hover_speed * rng.uniform(0.7, 1.3, size=4)
    return np.concatenate([rng.normal(size=3), rng.normal(size=3) * 3, q,
                           rng.normal(size=3), w])


def rotorpy_derivative(vehicle, x, cmd, wind):
    """RotorPy's `_s_dot_fn` in hsmc's layout (its quaternion is x, y, z, w)."""
    s = np.zeros(20)
    s[0:6] = x[0:6]
    s[6:10] = [x[7], x[8], x[9], x[6]]
    s[10:13] = x[10:13]
    s[13:16] = wind
    s[16:20] = x[13:17]
    d = vehicle._s_dot_fn(0.0, s, np.asarray(cmd))
    return np.concatenate([d[0:6], [d[9], d[6], d[7], d[8]], d[10:13], d[16:20]])


class RigidBodyAgainstRotorPy(unittest.TestCase):
    def test_the_derivative_is_rotorpys(self):
        rng = np.random.default_rng(7)
        for name, params in [("crazyflie", crazyflie), ("hummingbird", hummingbird)]:
            for aero in [True, False]:
                body = hsmc.RigidBody(name, aero=aero)
                theirs = Multirotor(params, aero=aero, enable_ground=False)
                for _ in range(20):
                    x = random_state(rng, body)
                    cmd = body.hover_speed * rng.uniform(0.5, 1.3, size=4)
                    wind = rng.normal(size=3) * 2
                    ours = body.derivative(x, cmd, wind)
                    want = rotorpy_derivative(theirs, x, cmd, wind)
                    scale = np.maximum(np.abs(want), 1e-6)
                    err = np.max(np.abs(ours - want) / scale)
                    self.assertLess(err, 1e-9, f"{name} aero={aero}: {ours} {want}")

    def test_aerodynamics_change_the_derivative(self):
        body, bare = hsmc.RigidBody("hummingbird"), hsmc.RigidBody("hummingbird", aero=False)
        x = random_state(np.random.default_rng(1), body)
        cmd = [body.hover_speed] * 4
        self.assertGreater(np.max(np.abs(body.derivative(x, cmd) - bare.derivative(x, cmd))), 1e-3)


class RigidBodyArguments(unittest.TestCase):
    def test_refusals_name_the_argument(self):
        body = hsmc.RigidBody("crazyflie")
        good = np.array([0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1.0])
        cases = [
            (lambda: hsmc.RigidBody("x500"), "airframe: unknown 'x500'"),
            (lambda: body.derivative(good[:16], [0] * 4), "state: needs 17 values"),
            (lambda: body.derivative(good * 2, [0] * 4), "state: the quaternion"),
            (lambda: body.derivative(good, [0, 0, np.nan, 0]), "rotor_speed_cmd: element 2 is not finite"),
            (lambda: body.step(good, [0] * 4, dt=0.0), "dt: must be > 0"),
            (lambda: body.step(good, [0] * 4, dt=1e4), "dt: at most 1000 s"),
            (lambda: body.step(good, [0] * 4, wind=[1, 2]), "wind: needs 3 values"),
        ]
        for call, msg in cases:
            with self.assertRaises(ValueError) as e:
                call()
            self.assertIn(msg, str(e.exception))
            self.assertNotIn("\n", str(e.exception))

    def test_euler_gives_the_zyx_angles(self):
        body = hsmc.RigidBody("paper")
        half = 0.5 * 0.4
        x = np.zeros(17)
        x[6], x[9] = np.cos(half), np.sin(half)   # yawed by 0.4 rad
        x[10:13] = [0.1, 0.2, 0.3]                # level: Euler rates = body rates
        e = body.euler(x)
        self.assertAlmostEqual(e[5], 0.4, places=14)
        np.testing.assert_allclose(e[9:12], [0.1, 0.2, 0.3], atol=1e-15)
        self.assertEqual(list(e[3:5]), [0.0, 0.0])

    def test_a_step_is_its_sub_steps(self):
        body = hsmc.RigidBody("hummingbird")
        x = random_state(np.random.default_rng(3), body)
        cmd = [body.hover_speed * 1.1] * 4
        # 10 ms are ten 1 ms sub-steps: the same as ten steps of 1 ms.
        once = body.step(x, cmd, dt=0.01)
        ten = x
        for _ in range(10):
            ten = body.step(ten, cmd, dt=0.001)
        np.testing.assert_array_equal(once, ten)

    def test_a_configuration_builds_the_simulated_body(self):
        # The nominal airframe through a configuration is the named one...
        x = random_state(np.random.default_rng(5), hsmc.RigidBody("crazyflie"))
        cmd = [2000.0, 2100.0, 1900.0, 2050.0]
        same = hsmc.RigidBody("crazyflie", config={})
        np.testing.assert_array_equal(same.derivative(x, cmd),
                                      hsmc.RigidBody("crazyflie").derivative(x, cmd))
        # ... and what the configuration sets over it acts: 10 % more mass
        # lowers the thrust acceleration by 1/1.1, a slower motor lags more.
        heavy = hsmc.RigidBody("crazyflie", config={"vehicle": {"mass": 0.033},
                                                    "plant": {"tau_m": 0.144}})
        a, b = same.derivative(x, cmd), heavy.derivative(x, cmd)
        np.testing.assert_allclose(b[13:17], a[13:17] / 2, rtol=1e-12)
        g = np.array([0.0, 0.0, 9.81])
        np.testing.assert_allclose(b[3:6] + g, (a[3:6] + g) / 1.1, rtol=1e-12)
        self.assertAlmostEqual(heavy.mass, 0.033)


if __name__ == "__main__":
    unittest.main()
