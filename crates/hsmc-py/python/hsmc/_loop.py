"""The flight loop from Python: the flight controller for a plant of one's
own, the simulator's plant for a controller of one's own, the scenarios'
references and the resolved configuration."""

import json

import numpy as np

from . import _args, _native


class FlightController:
    """The flight-loop API: EKF, controller and actuator limits, one
    ``step`` per control period, for a plant written in Python.

    Parameters
    ----------
    controller : str
        One of ``hsmc.CONTROLLERS``.
    preset : str
        ``"default"`` (the flight loop flies the corrected loop order only).
    config : path, TOML string or dict, optional
        Settings over the preset, as in ``hsmc.run``.
    precision : {"f64", "f32"}
        Arithmetic inside (f32 as on a flight computer).

    Examples
    --------
    >>> fc = hsmc.FlightController("ahsmc")
    >>> cmd = fc.step(np.zeros(12), [0, 0, 1, 0], 0.01)
    >>> cmd["fz"] > 0
    True
    """

    def __init__(self, controller, preset="default", config=None, precision="f64"):
        src = _args.source(preset, config)
        self._fc = _native.FlightController(_args.text(controller, "controller"), src,
                                            _args.text(precision, "precision"))

    def step(self, y, position, dt, velocity=None, acceleration=None, jerk=None,
             channels=0x0FFF):
        """One control period.

        Parameters
        ----------
        y : array-like of 12 floats
            The measured state (x, y, z in m, phi, theta, psi in rad, then
            their rates); non-finite values are skipped and counted.
        position : array-like of 4 floats
            The reference [x, y, z, psi]; ``velocity``, ``acceleration``
            and ``jerk`` its derivatives (zeros if omitted).
        dt : float
            Time since the last step (s).
        channels : int
            Bit mask of the components of ``y`` that arrived (bit i for
            component i; 0xFFF all).

        Returns
        -------
        dict
            ``fz`` (N), ``torque`` (3, N·m), ``rotor_speed`` (4, rad/s),
            ``saturated``, ``measurement_rejected``.
        """
        r = np.concatenate([
            _args.array(position, "position", 4),
            _args.optional_array(velocity, "velocity", 4),
            _args.optional_array(acceleration, "acceleration", 4),
            _args.optional_array(jerk, "jerk", 4),
        ])
        channels = _args.integer(channels, "channels", 0, 0xFFFF)
        return self._fc.step(_args.array(y, "y", 12), r, float(_args.number(dt, "dt")), channels)

    def reset(self):
        """Back to the initial estimate and controller state; counters cleared."""
        self._fc.reset()

    @property
    def estimate(self):
        """The a posteriori estimate of the last step (12 floats, state order)."""
        return self._fc.estimate

    @property
    def covariance(self):
        """The filter's covariance P (12 x 12)."""
        return self._fc.covariance

    @property
    def last_step(self):
        """What the last step computed: ``command`` [Fz, C1, C2, C3] before
        the limits, ``attitude_ref`` [phi_r, theta_r, psi_r], ``surfaces``
        (the position loop's sliding surfaces; empty for PID),
        ``top_surface`` and ``lyapunov`` (V = S²/2; None for the
        baselines), ``applied`` (the wrench after the limits),
        ``rotor_speed``, ``thrust_clamped``, ``rotor_saturated`` and
        ``nis`` (of the last update)."""
        return self._fc.last_step

    @property
    def controller(self):
        """The controller's name."""
        return self._fc.controller

    @property
    def precision(self):
        """"f64" or "f32"."""
        return self._fc.precision

    @property
    def update_status(self):
        """What the filter did with the last measurement: "updated",
        "predicted" or "rejected"."""
        return self._fc.update_status

    @property
    def counters(self):
        """Counts of refused or repaired inputs since construction or reset."""
        return self._fc.counters


class ImuFlightController:
    """The flight loop on an IMU: IMU samples and aiding measurements go in
    as they arrive, the IMU EKF keeps the estimate, and ``control`` turns
    it into a command once per control period.

    Parameters
    ----------
    controller : str
        One of ``hsmc.CONTROLLERS``.
    config : path, TOML string or dict, optional
        Settings over the default preset, as in ``hsmc.run``.
    airframe, sensors, estimator : str, optional
        As ``hsmc.run``'s; ``sensors="mocap"`` or ``"gps"`` picks the IMU EKF
        and its settings.

    Examples
    --------
    >>> fc = hsmc.ImuFlightController("se3", airframe="hummingbird", sensors="mocap")
    >>> for k in range(1, 11):
    ...     _ = fc.push_imu(k * 0.002, [0, 0, 0], [0, 0, 9.81])
    >>> fc.push_aiding("position", 0.01, [0, 0, 0], [1e-3] * 3)
    True
    >>> fc.control([0, 0, 0, 0])["fz"] > 0
    True
    """

    def __init__(self, controller, config=None, *, airframe=None, sensors=None, estimator=None):
        src = _args.source("default", config, airframe=airframe, plant="rigid-body",
                           sensors=sensors, estimator=estimator)
        self._fc = _native.ImuFlightController(_args.text(controller, "controller"), src)

    def push_imu(self, t, gyro, accel, clipped=(False, False, False)):
        """An IMU sample: the interval ending at ``t`` (s), its mean body
        rate (3, rad/s) and specific force (3, m/s²); ``clipped`` the
        accelerometer axes that reached their full scale in the interval.
        False if refused, and counted in ``stats``: not finite, beyond the
        configured full scale (``sensors.imu.gyro_range``, ``accel_range``;
        ``imu_out_of_range``), not later than the last, less than half an
        IMU period after it or more than 4 periods (``imu_timing``; the
        sample a period after a refused late one is taken, ``imu_resyncs``).
        The estimate stays finite."""
        flags = [bool(c) for c in _args.array(clipped, "clipped", 3)]
        return self._fc.push_imu(float(_args.number(t, "t")), _args.array(gyro, "gyro", 3),
                                 _args.array(accel, "accel", 3), flags)

    def push_aiding(self, kind, t, values, sigma):
        """A measurement taken at ``t`` (s): ``kind`` ``"position"`` (3 values,
        3 σ, m), ``"velocity"`` (3, 3), ``"attitude"`` (quaternion w, x, y, z,
        1 σ in rad), ``"height"`` (1, 1) or ``"magnetometer"`` (the field in
        the body frame, 3, and the heading σ). False if refused: older than
        the estimator's horizon (``late``), not finite (``refused``), or what
        no sensor gives (``implausible`` per kind): σ ≤ 0, a quaternion whose
        norm is more than 0.01 from 1, a magnetometer reading weaker than
        1e-6 or within 3° of vertical, a time more than 1 s after the newest
        IMU sample."""
        v = np.atleast_1d(np.asarray(values, dtype=np.float64))
        s = np.atleast_1d(np.asarray(sigma, dtype=np.float64))
        return self._fc.push_aiding(_args.text(kind, "kind"), float(_args.number(t, "t")),
                                    np.ascontiguousarray(v), np.ascontiguousarray(s))

    def control(self, position, velocity=None, acceleration=None, jerk=None):
        """One control period toward the reference [x, y, z, psi] (and its
        derivatives): ``fz``, ``torque``, ``rotor_speed``, ``saturated``."""
        r = np.concatenate([
            _args.array(position, "position", 4),
            _args.optional_array(velocity, "velocity", 4),
            _args.optional_array(acceleration, "acceleration", 4),
            _args.optional_array(jerk, "jerk", 4),
        ])
        return self._fc.control(r)

    @property
    def estimate(self):
        """The 12-state estimate the controller takes (Euler angles)."""
        return self._fc.estimate

    @property
    def stats(self):
        """What the estimator took, fused, rejected and refused: counts
        ``imu_samples``, ``imu_refused`` (all refused samples),
        ``imu_out_of_range``, ``imu_timing``, ``imu_resyncs``, ``late``,
        ``refused``, and per kind (position, velocity, attitude, height,
        heading, fake_position) ``fused``, ``rejected`` and ``implausible``."""
        return self._fc.stats

    @property
    def counters(self):
        """The flight loop's counts: ``steps`` (control periods),
        ``invalid_reference`` (a non-finite reference, the last finite one
        flown instead), ``invalid_commands`` (a non-finite command, the last
        one applied again); the paper filter's counts stay 0 here."""
        return self._fc.counters


class Controller:
    """One controller of the table on its own, one control period per
    call: no estimator, no actuator limits, the rigid body's true state in.
    For checking a controller against another implementation of it (a
    firmware's) or flying it in a loop of your own.

    Parameters
    ----------
    name : str
        One of ``hsmc.CONTROLLERS``.
    airframe : str, optional
        One of ``hsmc.AIRFRAMES``: its nominal vehicle and its gains
        (the tuned ones for a real airframe, as ``hsmc.run``).
    config : path, TOML string or dict, optional
        Settings over the default preset (``[controllers.<name>]`` gains,
        ``[vehicle]``, ``[simulation] ts``).

    The controller assumes one call every ``ts`` seconds (its integrators
    and differences use it); ``t`` must not go backwards without
    ``reset()``.

    Examples
    --------
    >>> c = hsmc.Controller("mellinger", airframe="crazyflie")
    >>> hover = [0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0]
    >>> out = c.control(0.0, hover, {"pos": [0, 0, 1]})
    >>> round(out["thrust"] / (0.03 * 9.81), 2)
    0.97
    """

    def __init__(self, name, airframe=None, config=None):
        src = _args.source("default", config, airframe=airframe)
        self._c = _native.Controller(_args.text(name, "name"), src)

    def reset(self):
        """Forgets the integrators and the previous step."""
        self._c.reset()

    def control(self, t, state, reference):
        """One control period.

        Parameters
        ----------
        t : float
            Time (s).
        state : array-like of 13 floats
            ``[x, y, z, vx, vy, vz, qw, qx, qy, qz, p, q, r]``: world
            position and velocity (z up), the body-to-world quaternion
            (scalar first, unit norm), body rates (FLU, rad/s).
        reference : dict
            ``pos``, ``vel``, ``acc`` (3 each, world frame), ``yaw`` (rad)
            and ``yaw_rate`` (rad/s); a missing key is zero.

        Returns
        -------
        dict
            ``thrust`` (N, along body z) and ``torque`` ([Mx, My, Mz], N·m).
        """
        if not isinstance(reference, dict):
            raise TypeError(
                f"reference: expected a dict with pos, vel, acc, yaw, yaw_rate "
                f"(got {type(reference).__name__})")
        unknown = set(reference) - {"pos", "vel", "acc", "yaw", "yaw_rate"}
        if unknown:
            raise ValueError(f"reference: unknown key {sorted(unknown)[0]!r} "
                             "(pos, vel, acc, yaw, yaw_rate)")
        r = np.concatenate([
            _args.optional_array(reference.get("pos"), "reference pos", 3),
            _args.optional_array(reference.get("vel"), "reference vel", 3),
            _args.optional_array(reference.get("acc"), "reference acc", 3),
            [_args.scalar(reference.get("yaw", 0.0), "reference yaw"),
             _args.scalar(reference.get("yaw_rate", 0.0), "reference yaw_rate")],
        ])
        thrust, torque = self._c.control(_args.scalar(t, "t"),
                                         _args.array(state, "state", 13), r)
        return {"thrust": thrust, "torque": np.array(torque)}

    @property
    def name(self):
        """The controller's name."""
        return self._c.name

    @property
    def ts(self):
        """The control period (s) it assumes between calls."""
        return self._c.ts


class Plant:
    """The simulator's plant (its integrator, sub-steps, disturbances and
    measurement noise), stepped by a controller of your own, as the C
    interface's ``hsmc_plant_*``.

    Parameters
    ----------
    preset, config, faults
        As in ``hsmc.run``; ``[plant]`` keys make it differ from the model
        the flight controller knows (``[vehicle]``).
    seed : int
        Seed of the noise and disturbances.

    Examples
    --------
    >>> plant, fc = hsmc.Plant(), hsmc.FlightController("pid")
    >>> for _ in range(100):
    ...     plant.step(fc.step(plant.measure(), [0, 0, 1, 0], plant.ts))
    """

    def __init__(self, preset="default", config=None, seed=1, *, faults=None):
        self._plant = _native.Plant(_args.source(preset, config, faults),
                                    _args.integer(seed, "seed"))

    def measure(self):
        """A noisy measurement of the state (12 floats)."""
        return self._plant.measure()

    def step(self, command):
        """One control period (``ts``) with the command held: a dict from
        ``FlightController.step`` or [Fz, C1, C2, C3] (N, N·m)."""
        if isinstance(command, dict):
            try:
                u = [command["fz"], *command["torque"]]
            except (KeyError, TypeError):
                raise ValueError("command: a dict needs 'fz' and 'torque' (3 values)") from None
        else:
            u = command
        self._plant.step(_args.array(u, "command", 4))

    @property
    def state(self):
        """The true state (12 floats)."""
        return self._plant.state

    @property
    def ts(self):
        """The control period (s)."""
        return self._plant.ts


def reference(scenario, t, preset="default", config=None):
    """The reference of a scenario at time ``t`` (a float or an array of
    times, s), with its analytic derivatives.

    Returns
    -------
    dict
        ``position``, ``velocity``, ``acceleration``, ``jerk``: the
        [x, y, z] part (m, m/s, m/s², m/s³), shape (3,) for a float ``t``
        and (n, 3) for an array; ``yaw``, ``yaw_rate``,
        ``yaw_acceleration``, ``yaw_jerk`` (rad, rad/s, ...), a float or
        (n,).

    Examples
    --------
    >>> r = hsmc.reference("trajectory", [0.0, 2.5])
    >>> r["position"].shape, round(float(r["velocity"][0, 0]), 4)
    ((2, 3), 0.6283)
    """
    scalar = np.ndim(t) == 0
    try:
        times = np.ascontiguousarray(np.ravel(t), dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(f"t: expected a number or an array of numbers (got {type(t).__name__})") from None
    raw = _native.reference(_args.text(scenario, "scenario"), times, _args.source(preset, config))
    out = {}
    for part, yaw in [("position", "yaw"), ("velocity", "yaw_rate"),
                      ("acceleration", "yaw_acceleration"), ("jerk", "yaw_jerk")]:
        a = raw[part]
        out[part] = a[0, :3] if scalar else a[:, :3]
        out[yaw] = float(a[0, 3]) if scalar else a[:, 3]
    return out


def config(preset="default", config=None, *, faults=None, duration=None, scenario=None,
           controller=None, airframe=None, plant=None, sensors=None, estimator=None):
    """The resolved configuration as a dict nested as the TOML: the preset,
    ``config`` over it, the ``airframe`` and ``plant`` (as ``hsmc.run``'s)
    and the ``faults`` rows; with ``scenario`` and
    ``controller`` also their per-scenario and per-controller settings
    (``duration`` needs ``scenario``). What ``hsmc config --print`` shows.

    Examples
    --------
    >>> hsmc.config(config={"vehicle": {"mass": 2.5}})["vehicle"]["mass"]
    2.5
    """
    src = _args.source(preset, config, faults, duration, airframe, plant, sensors, estimator)
    if scenario is not None:
        _args.text(scenario, "scenario")
    if controller is not None:
        _args.text(controller, "controller")
    return json.loads(_native.config_json(src, scenario, controller))
