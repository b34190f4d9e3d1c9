"""``RigidBody``: the rigid-body plant for a controller designed in Python."""

from . import _args, _native

#: The airframes ``RigidBody`` knows (the core's list).
AIRFRAMES = list(_native.AIRFRAMES)


class RigidBody:
    """A rigid-body quadrotor: quaternion attitude, rotor speeds with
    first-order motors and RotorPy's aerodynamics (rotor drag, parasitic
    drag, translational lift, flapping), as ``hsmc_core::rigid_body``.

    The state is 17 floats: position (m) and velocity (m/s) in a world
    frame with z up, the unit quaternion body-to-world (w, x, y, z), the
    body rates (rad/s; body x forward, y left, z up) and the four rotor
    speeds (rad/s). The rotor speed command is clamped to the motors'
    range (``rotor_range``); ``wind`` is the world-frame wind (m/s), which
    acts through the airspeed only.

    Parameters
    ----------
    airframe : str
        ``"crazyflie"`` or ``"hummingbird"`` (RotorPy 3.0's parameters),
        or ``"paper"`` (the paper's 1.96 kg vehicle in its "+" layout, no
        aerodynamics, no motor lag).
    aero : bool
        The aerodynamic terms on (the paper airframe has none either way).
    config : path, TOML string or dict, optional
        A configuration (as ``hsmc.run``'s) whose plant to build instead:
        the airframe's nominal values with the configuration's
        ``[vehicle]``, ``[rotors]`` and ``[plant]`` over them (mass, rotor
        constants, ``plant.tau_m``, ...), the body the simulator flies.

    Examples
    --------
    >>> body = hsmc.RigidBody("crazyflie")
    >>> w = body.hover_speed
    >>> x = np.array([0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, w, w, w, w])
    >>> float(abs(body.derivative(x, [w] * 4)).max()) < 1e-12  # hover
    True
    >>> x = body.step(x, [1.05 * w] * 4, dt=0.5)   # 5 % faster: it climbs
    >>> round(float(x[2]), 3), round(float(x[13]), 1)
    (1.092, 1877.9)
    """

    def __init__(self, airframe="hummingbird", aero=True, config=None):
        airframe = _args.text(airframe, "airframe")
        aero = _args.flag(aero, "aero")
        if config is None:
            self._body = _native.RigidBody(airframe, aero)
        else:
            # The configuration's airframe: its [vehicle], [rotors] and
            # [plant] over the airframe's nominal values.
            src = _args.source("default", config, airframe=airframe)
            self._body = _native.RigidBody.configured(src, aero)

    def derivative(self, state, rotor_speed_cmd, wind=(0.0, 0.0, 0.0)):
        """The state's time derivative (17 floats) for the rotor speed
        command (4 floats, rad/s) and the wind (3 floats, m/s)."""
        return self._body.derivative(_args.array(state, "state", 17),
                                     _args.array(rotor_speed_cmd, "rotor_speed_cmd", 4),
                                     _args.array(wind, "wind", 3))

    def step(self, state, rotor_speed_cmd, wind=(0.0, 0.0, 0.0), dt=0.01):
        """The state after ``dt`` seconds with the command and the wind
        held: RK4 in sub-steps of at most 1 ms, the quaternion renormalised
        after each."""
        return self._body.step(_args.array(state, "state", 17),
                               _args.array(rotor_speed_cmd, "rotor_speed_cmd", 4),
                               _args.array(wind, "wind", 3),
                               _args.number(dt, "dt"))

    def euler(self, state):
        """The 12 quantities the flight controller measures (the order of
        ``hsmc.columns()[1:13]``): position, ZYX roll, pitch and yaw,
        velocity, and the Euler angle rates of the body rates."""
        return self._body.euler(_args.array(state, "state", 17))

    @property
    def hover_speed(self):
        """The rotor speed (rad/s) at which four rotors carry the weight."""
        return self._body.hover_speed

    @property
    def mass(self):
        """The mass (kg)."""
        return self._body.mass

    @property
    def rotor_range(self):
        """The motors' (min, max) rotor speed (rad/s)."""
        return self._body.rotor_range


__all__ = ["AIRFRAMES", "RigidBody"]
