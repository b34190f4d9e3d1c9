"""Argument checks and conversions shared by the public functions: every
bad argument raises ValueError (or TypeError for a wrong type) with one
line that names it."""

import json
import numbers
import os

import numpy as np

_U64_MAX = 2**64 - 1


def integer(value, name, low=0, high=_U64_MAX):
    """`value` as an int in [low, high]."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name}: expected an integer (got {type(value).__name__})")
    value = int(value)
    if not low <= value <= high:
        raise ValueError(f"{name}: must be in {low}..={high} (got {value})")
    return value


def number(value, name):
    """`value` as a finite float, or None."""
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a number of seconds (got {type(value).__name__})")
    return float(value)


def scalar(value, name):
    """`value` (a real number, not a bool) as a float."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name}: expected a number (got {type(value).__name__})")
    return float(value)


def text(value, name):
    if not isinstance(value, str):
        raise TypeError(f"{name}: expected a string (got {type(value).__name__})")
    return value


def flag(value, name):
    """`value` as a bool: True or False (numpy's too), never a truthy string."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise TypeError(f"{name}: expected True or False (got {type(value).__name__})")


def _finite_config(value, path="config"):
    """Names the first entry of a configuration dict that TOML through JSON
    cannot carry: a number that is not finite, an integer beyond 64 bits."""
    if isinstance(value, dict):
        for k, v in value.items():
            _finite_config(v, f"{path}.{k}" if path != "config" else f"config: {k}")
    elif isinstance(value, (list, tuple, np.ndarray)):
        for i, v in enumerate(value):
            _finite_config(v, f"{path}[{i}]")
    elif isinstance(value, (bool, np.bool_)):
        return
    elif isinstance(value, numbers.Integral):
        if not -2**63 <= int(value) < 2**63:
            raise ValueError(f"{path} = {int(value):.3e}: an integer beyond 64 bits")
    elif isinstance(value, numbers.Real) and not np.isfinite(float(value)):
        raise ValueError(f"{path} = {float(value)}: not a finite number")


def _plain(value):
    """numpy scalars and arrays inside a configuration dict, as JSON takes them."""
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"config: a value of type {type(value).__name__} has no TOML form")


def names(value, name):
    """A comma-separated string or a sequence of strings, as a list."""
    if value is None:
        return []
    if isinstance(value, str):
        return [v.strip() for v in value.split(",") if v.strip()]
    try:
        out = list(value)
    except TypeError:
        raise TypeError(f"{name}: expected a string or a list of strings (got {type(value).__name__})") from None
    for v in out:
        text(v, name)
    return out


def is_path(value):
    """Whether a configuration names a file: an ``os.PathLike``, or a
    ``str`` with no newline and no ``=`` (TOML text has one or the other)."""
    return isinstance(value, os.PathLike) or (
        isinstance(value, str) and "\n" not in value and "=" not in value)


def read_text(value, name):
    """The text of the file ``value`` names (ValueError naming ``name``)."""
    path = os.fspath(value)
    try:
        with open(path, encoding="utf-8") as f:
            return f.read()
    except OSError as e:
        raise ValueError(f"{name}: cannot read {path}: {e.strerror}") from None


def source(preset, config, faults=None, duration=None, airframe=None, plant=None,
           sensors=None, estimator=None):
    """The configuration as the native module takes it:
    (preset, kind, text, faults, duration, airframe, plant, sensors, estimator)."""
    text(preset, "preset")
    if config is None:
        kind, body = "none", ""
    elif is_path(config):
        kind, body = "path", os.fspath(config)
    elif isinstance(config, str):
        kind, body = "toml", config
    elif isinstance(config, dict):
        _finite_config(config)
        try:
            body = json.dumps(config, default=_plain, allow_nan=False)
        except ValueError as e:
            raise ValueError(f"config: {e}") from None
        kind = "json"
    else:
        raise TypeError(
            f"config: expected a path, a TOML string or a dict (got {type(config).__name__})"
        )
    return (preset, kind, body, names(faults, "faults"), number(duration, "duration"),
            None if airframe is None else text(airframe, "airframe"),
            None if plant is None else text(plant, "plant"),
            None if sensors is None else text(sensors, "sensors"),
            None if estimator is None else text(estimator, "estimator"))


def array(value, name, size):
    """`value` (any array-like of numbers) as a contiguous float64 array of `size`."""
    try:
        a = np.ascontiguousarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        dtype = getattr(value, "dtype", type(value).__name__)
        raise TypeError(f"{name}: expected {size} numbers (got {dtype})") from None
    if a.ndim != 1 or a.shape[0] != size:
        raise ValueError(f"{name}: needs {size} values in one dimension (got shape {a.shape})")
    return a


def optional_array(value, name, size):
    return np.zeros(size) if value is None else array(value, name, size)
