"""Keyword arguments checked before they reach the extension, so that a
wrong type is a ValueError naming the argument, as a wrong value is."""

import numbers

import numpy as np


def real(value, name):
    """A float from any real number (not a bool)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (numbers.Real, np.number)) or isinstance(
                value, (complex, np.complexfloating)):
        raise ValueError(f"{name} takes a real number, got {value!r}")
    return float(value)


def integer(value, name):
    """An int from any integer (not a bool, not a float)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (numbers.Integral, np.integer)):
        raise ValueError(f"{name} takes an integer, got {value!r}")
    return int(value)


def seed(value, name="seed"):
    number = integer(value, name)
    if not 0 <= number < 2**64:
        raise ValueError(f"{name} must be in [0, 2^64), got {number}")
    return number


def text(value, name):
    if not isinstance(value, str):
        raise ValueError(f"{name} takes a name (a str), got {value!r}")
    return value


def flag(value, name):
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} takes True or False, got {value!r}")
    return bool(value)


def optional(check, value, name):
    """``check(value, name)``, or None for None."""
    return None if value is None else check(value, name)


def bounded_integer(value, name, low=-2**31, high=2**31 - 1):
    """An int in [low, high]: the C++ side counts in 32 or 64 bits, and a
    larger Python int would not convert."""
    number = integer(value, name)
    if not low <= number <= high:
        raise ValueError(f"{name} must be in [{low}, {high}], got {number}")
    return number


def real_array(value, name):
    """``value`` as a C-ordered float64 array; dtypes that are not real
    numbers (object, complex, strings, bools) raise ValueError naming
    ``name``."""
    try:
        array = np.asarray(value)
    except ValueError as error:  # ragged nested lists
        raise ValueError(f"{name}: not a rectangular array ({error})") from None
    if array.dtype == bool or not (np.issubdtype(array.dtype, np.floating)
                                   or np.issubdtype(array.dtype, np.integer)):
        raise ValueError(f"{name} must hold real numbers, got dtype "
                         f"{array.dtype}")
    return np.ascontiguousarray(array, dtype=np.float64)


def model(value):
    """The model every function takes first: an Mdp, not its arrays."""
    from bellman import _bellman  # the extension imports nothing back
    if not isinstance(value, _bellman.Mdp):
        raise ValueError("expected a model (bellman.Mdp, from from_arrays, "
                         f"load, ...), got {type(value).__name__}")
    return value
