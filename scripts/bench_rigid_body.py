"""hsmc's rigid-body plant against RotorPy's Multirotor on the same
airframe and inputs, per simulated second (BENCHMARKS.md).

Both fly 1 s of a hovering Hummingbird with aerodynamics, 0.01 s control
periods, the rotor command alternating around hover: RotorPy with its own
integrator (scipy's solve_ivp, RK45), hsmc with RK4 in 1 ms sub-steps,
each called once per period from Python. Needs the hsmc package and
`pip install --no-deps rotorpy==3.0.0` (numpy and scipy).

    python scripts/bench_rigid_body.py [--repeat 5]
"""

import argparse
import time

import numpy as np

import hsmc
from rotorpy.vehicles.hummingbird_params import quad_params
from rotorpy.vehicles.multirotor import Multirotor

DT, STEPS = 0.01, 100


def commands(w):
    return [np.array([1.02, 0.98, 1.01, 0.99]) * w, np.array([0.99, 1.01, 0.98, 1.02]) * w]


def rotorpy_second():
    vehicle = Multirotor(quad_params, aero=True, enable_ground=False)
    w = np.sqrt(quad_params["mass"] * 9.81 / (4 * quad_params["k_eta"]))
    state = {"x": np.array([0.0, 0.0, 1.0]), "v": np.zeros(3), "q": np.array([0.0, 0.0, 0.0, 1.0]),
             "w": np.zeros(3), "wind": np.array([2.0, -1.0, 0.0]), "rotor_speeds": np.full(4, w)}
    cmd = commands(w)
    start = time.perf_counter()
    for k in range(STEPS):
        state = vehicle.step(state, {"cmd_motor_speeds": cmd[k % 2]}, DT)
    return time.perf_counter() - start, state["x"]


def hsmc_second():
    body = hsmc.RigidBody("hummingbird")
    w = body.hover_speed
    x = np.array([0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, w, w, w, w], dtype=float)
    cmd, wind = commands(w), np.array([2.0, -1.0, 0.0])
    start = time.perf_counter()
    for k in range(STEPS):
        x = body.step(x, cmd[k % 2], wind, DT)
    return time.perf_counter() - start, x[:3]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    n = ap.parse_args().repeat
    theirs, ours = [], []
    for _ in range(n):  # interleaved
        t, p_theirs = rotorpy_second()
        theirs.append(t)
        t, p_ours = hsmc_second()
        ours.append(t)
    print(f"RotorPy Multirotor: {min(theirs) * 1e3:.1f} ms per simulated second (min of {n})")
    print(f"hsmc RigidBody:     {min(ours) * 1e3:.3f} ms per simulated second (min of {n})")
    print(f"ratio: {min(theirs) / min(ours):.0f}x; final positions differ by "
          f"{np.max(np.abs(np.asarray(p_theirs) - np.asarray(p_ours))):.2e} m")


if __name__ == "__main__":
    main()
