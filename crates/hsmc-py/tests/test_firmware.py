"""hsmc's controllers that follow the Crazyflie firmware, against the
firmware itself through its Python bindings (``cffirmware``).

The bindings are built from a firmware checkout of the user's
(docs/testing.md: ``make cf2_defconfig && make bindings_python``, swig from
Debian) and found on ``sys.path`` or in ``$CRAZYFLIE_FIRMWARE/build``.
Without them these tests skip; nothing of the firmware is in this
repository.

Units: the firmware's legacy ``control_t`` gives thrust in counts and
int16 roll, pitch and yaw commands. With its default build
(src/platform/interface/platform_defaults_cf2.h: ``THRUST_MAX`` 0.12 N per
motor, ``ARM_LENGTH`` 0.046 m, ``THRUST2TORQUE`` 0.0069928948992470565 m;
src/drivers/src/motors.c: a count is THRUST_MAX/65535 N; the legacy mixer of
power_distribution_quadrotor.c) a command is F = 4 n thrust,
τx = 2 a n roll, τy = −2 a n pitch, τz = −4 c n yaw, with n newtons per
count and a = ARM_LENGTH/√2. These are computed here from the firmware's
numbers, not taken from hsmc.
"""

import math
import os
import sys
import unittest

import numpy as np

import hsmc

if os.environ.get("CRAZYFLIE_FIRMWARE"):
    sys.path.insert(0, os.path.join(os.environ["CRAZYFLIE_FIRMWARE"], "build"))
try:
    import cffirmware
except ImportError:  # pragma: no cover - depends on the machine
    cffirmware = None

N_PER_COUNT = 0.12 / 65535.0
ARM = 0.046 / math.sqrt(2.0)
C_YAW = 0.0069928948992470565
# The firmware's controllers assume CF_MASS = 0.029 kg and g = 9.81 and run
# at ATTITUDE_RATE = 500 Hz.
WEIGHT = 0.029 * 9.81
CONFIG = 'gains = "paper"\n[vehicle]\nmass = 0.029\n[simulation]\nts = 0.002\n'


def wrench_of(control):
    """The firmware's legacy command in newtons and newton-metres (FLU)."""
    return (4.0 * N_PER_COUNT * control.thrust,
            np.array([2.0 * ARM * N_PER_COUNT * control.roll,
                      -2.0 * ARM * N_PER_COUNT * control.pitch,
                      -4.0 * C_YAW * N_PER_COUNT * control.yaw]))


def quat_mul(a, b):
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
                     w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
                     w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])


class Flight:
    """A random walk of state and reference near hover, in hsmc's units,
    written into the firmware's structs each step."""

    def __init__(self, seed, spread):
        self.rng = np.random.default_rng(seed)
        self.spread = spread
        g = self.rng
        self.pos = g.normal(size=3) * 0.2 * spread + [0, 0, 1]
        self.vel = g.normal(size=3) * 0.2 * spread
        axis = g.normal(size=3)
        half = 0.5 * g.uniform(0, 0.3 * spread)
        self.q = np.concatenate([[math.cos(half)], math.sin(half) * axis / np.linalg.norm(axis)])
        self.omega = g.normal(size=3) * 0.05 * spread
        self.ref = {"pos": self.pos + g.normal(size=3) * 0.2 * spread,
                    "vel": g.normal(size=3) * 0.1 * spread,
                    "acc": g.normal(size=3) * 0.2 * spread,
                    "yaw": float(g.uniform(-1, 1)),
                    "yaw_rate": float(g.normal() * 0.1 * spread)}

    def advance(self, dt):
        # Mean-reverting, so that the open-loop walk stays near hover as a
        # flight does (a free walk drifts to states no flight reaches).
        g = self.rng
        self.pos = self.pos + self.vel * dt
        self.vel = self.vel + (g.normal(size=3) * 0.5 * self.spread - self.vel) * dt
        self.omega = self.omega + (g.normal(size=3) * 2.0 * self.spread - 2.0 * self.omega) * dt
        dq = np.concatenate([[1.0], 0.5 * self.omega * dt])
        self.q = quat_mul(self.q, dq)
        self.q /= np.linalg.norm(self.q)

    def state(self):
        return np.concatenate([self.pos, self.vel, self.q, self.omega])

    def firmware(self):
        fw = cffirmware
        sp, st, se = fw.setpoint_t(), fw.state_t(), fw.sensorData_t()
        sp.mode.x = sp.mode.y = sp.mode.z = fw.modeAbs
        sp.mode.yaw = fw.modeAbs
        r = self.ref
        sp.position.x, sp.position.y, sp.position.z = map(float, r["pos"])
        sp.velocity.x, sp.velocity.y, sp.velocity.z = map(float, r["vel"])
        sp.acceleration.x, sp.acceleration.y, sp.acceleration.z = map(float, r["acc"])
        sp.attitude.yaw = math.degrees(r["yaw"])
        sp.attitudeRate.roll = sp.attitudeRate.pitch = 0.0
        sp.attitudeRate.yaw = math.degrees(r["yaw_rate"])
        st.position.x, st.position.y, st.position.z = map(float, self.pos)
        st.velocity.x, st.velocity.y, st.velocity.z = map(float, self.vel)
        w, x, y, z = map(float, self.q)
        st.attitudeQuaternion.w, st.attitudeQuaternion.x = w, x
        st.attitudeQuaternion.y, st.attitudeQuaternion.z = y, z
        # The firmware's Euler attitude: degrees, legacy pitch sign.
        roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
        pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
        yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
        st.attitude.roll, st.attitude.pitch, st.attitude.yaw = (
            math.degrees(roll), -math.degrees(pitch), math.degrees(yaw))
        se.gyro.x, se.gyro.y, se.gyro.z = map(math.degrees, map(float, self.omega))
        return sp, st, se


class Agreement:
    """The largest differences seen, relative to the command's size."""

    def __init__(self, case):
        self.case = case
        self.worst = 0.0
        self.compared = 0

    def check(self, theirs, ours, what):
        f_fw, t_fw = theirs
        f, t = ours["thrust"], ours["torque"]
        # Thrust within 1e-4 of itself or of the weight, whichever is larger
        # (the firmware sums, in f32, forces of the weight's size: where
        # body z is nearly across the desired force their rounding is all
        # that is left of the thrust); each moment within 1e-4 of the
        # largest moment of the step plus the firmware's int16 rounding of
        # its command (one count, towards zero).
        count = np.array([2 * ARM, 2 * ARM, 4 * C_YAW]) * N_PER_COUNT
        scale = max(np.abs(t_fw).max(), np.abs(t).max())
        rel_f = abs(f - f_fw) / max(abs(f_fw), WEIGHT)
        over = np.abs(t - t_fw) - count
        rel_t = max(0.0, over.max()) / max(scale, 1e-12)
        self.worst = max(self.worst, rel_f, rel_t)
        self.compared += 1
        self.case.assertLess(rel_f, 1e-4, f"{what}: thrust {f} N, firmware {f_fw} N")
        self.case.assertLess(rel_t, 1e-4, f"{what}: torque {t} N·m, firmware {t_fw} N·m")


@unittest.skipIf(cffirmware is None,
                 "the Crazyflie firmware's Python bindings (cffirmware) are not importable: "
                 "see docs/testing.md to build them from a firmware checkout")
class MellingerAgainstTheFirmware(unittest.TestCase):
    def firmware(self):
        ctrl = cffirmware.controllerMellinger_t()
        cffirmware.controllerMellingerInit(ctrl)
        return ctrl

    def step_firmware(self, ctrl, flight, tick):
        control = cffirmware.control_t()
        sp, st, se = flight.firmware()
        cffirmware.controllerMellinger(ctrl, control, sp, se, st, tick)
        return wrench_of(control)

    def test_random_states_one_step(self):
        ours = hsmc.Controller("mellinger", airframe="crazyflie", config=CONFIG)
        agree = Agreement(self)
        for seed in range(300):
            flight = Flight(seed, spread=1.0)
            ours.reset()
            ctrl = self.firmware()
            theirs = self.step_firmware(ctrl, flight, 0)
            agree.check(theirs, ours.control(0.0, flight.state(), flight.ref), f"seed {seed}")
        print(f"\nmellinger, 300 random states: largest relative difference {agree.worst:.2e}")

    def test_a_sequence_with_the_integrators(self):
        ours = hsmc.Controller("mellinger", airframe="crazyflie", config=CONFIG)
        agree = Agreement(self)
        for seed in range(5):
            flight = Flight(100 + seed, spread=0.5)
            ours.reset()
            ctrl = self.firmware()
            for k in range(1000):
                theirs = self.step_firmware(ctrl, flight, 0)
                agree.check(theirs, ours.control(k * ours.ts, flight.state(), flight.ref),
                            f"seed {100 + seed} step {k}")
                flight.advance(ours.ts)
        # The integrators moved: the yaw integrator (ki_m_z = 500) and the
        # position ones have left zero, or the sequence tests nothing more.
        self.assertGreater(abs(ctrl.i_error_m_z), 1e-3)
        self.assertGreater(abs(ctrl.i_error_z), 1e-3)
        print(f"\nmellinger, 5 x 1000 steps: largest relative difference {agree.worst:.2e}")


@unittest.skipIf(cffirmware is None,
                 "the Crazyflie firmware's Python bindings (cffirmware) are not importable: "
                 "see docs/testing.md to build them from a firmware checkout")
class CrazyfliePidAgainstTheFirmware(unittest.TestCase):
    """The firmware's PID keeps its state in statics: each flight starts
    with a call on an odd tick (no loop runs) with another set-point mode,
    so that the next call sees a new mode and resets every PID to the
    state, as hsmc's does on its first step."""

    def start(self):
        cffirmware.controllerPidInit()
        sp = cffirmware.setpoint_t()
        sp.mode.x = cffirmware.modeVelocity
        cffirmware.controllerPid(cffirmware.control_t(), sp, cffirmware.sensorData_t(),
                                 cffirmware.state_t(), 1)

    def step_firmware(self, flight, k):
        control = cffirmware.control_t()
        sp, st, se = flight.firmware()
        # The stabilizer's tick at 1 kHz: the attitude loop runs on even
        # ticks (500 Hz), the position loop on every tenth (100 Hz).
        cffirmware.controllerPid(control, sp, se, st, 2 * k)
        return wrench_of(control)

    def fly(self, seeds, steps, spread):
        ours = hsmc.Controller("cf-pid", airframe="crazyflie", config=CONFIG)
        agree = Agreement(self)
        for seed in seeds:
            flight = Flight(seed, spread=spread)
            ours.reset()
            self.start()
            for k in range(steps):
                theirs = self.step_firmware(flight, k)
                agree.check(theirs, ours.control(k * ours.ts, flight.state(), flight.ref),
                            f"seed {seed} step {k}")
                flight.advance(ours.ts)
        return agree

    def test_random_states_one_step(self):
        agree = self.fly(range(300), 1, spread=1.0)
        print(f"\ncf-pid, 300 random states: largest relative difference {agree.worst:.2e}")

    def test_a_sequence_with_the_integrators(self):
        agree = self.fly(range(100, 105), 1000, spread=0.5)
        print(f"\ncf-pid, 5 x 1000 steps: largest relative difference {agree.worst:.2e}")


if __name__ == "__main__":
    unittest.main()
