"""Checks of an MDP's arrays and helpers of the algorithms, as pymdptoolbox's
``util`` module has them.

``check(P, R)`` raises an exception of ``bellman.mdptoolbox.error`` when P
and R do not describe an MDP: P is an (A, S, S) array or A square matrices
(a list, tuple, dict or object array of numpy arrays, numpy matrices or
scipy.sparse matrices); R is (S,), (S, A), (A, S, S) or A (S, S) matrices.
Each transition matrix must be square (``SquareError``), its rows must sum
to 1 within 10 machine epsilons (``StochasticError``) and its entries must
be non-negative (``NonNegativeError``); shapes that disagree raise
``InvalidError``. ``getSpan(W)`` is max W - min W, the quantity value
iteration's stopping rules compare.
"""

import numpy as _np
import scipy.sparse as _sp

from bellman.mdptoolbox import error as _error

# |row sum - 1| accepted by isStochastic: ten machine epsilons.
_ROW_SUM_TOLERANCE = 10 * _np.spacing(_np.float64(1))

_P_SHAPE = ("The transition probability array must have the shape (A, S, S) "
            "with S : number of states greater than 0 and A : number of "
            "actions greater than 0.")
_R_SHAPE = ("The reward matrix R must be an array of shape (A, S, S), "
            "(S, A) or (S,) with S : number of states greater than 0 and A : "
            "number of actions greater than 0.")
_SAME_SHAPE = ("Each element of a list of transition or reward matrices "
               "must be an S x S matrix: P[a].shape == (S, S), "
               "R[a].shape == (S, S).")


def _as_numeric(matrix):
    """``matrix`` as something with a shape and real entries: sparse and
    numpy arrays as they are, anything else through numpy; a value that is
    not numeric (a string, objects) raises TypeError."""
    if _sp.issparse(matrix) or isinstance(matrix, _np.ndarray):
        array = matrix
    else:
        array = _np.array(matrix)
    if array.dtype == object or not (_np.issubdtype(array.dtype, _np.number)
                                     or array.dtype == bool):
        raise TypeError(f"a transition matrix must hold numbers, got dtype "
                        f"{array.dtype}")
    return array


def _list_dimensions(arrays, place):
    """(count, rows, columns) of a list-like of 2-D matrices, all of one
    shape."""
    count = len(arrays)
    try:
        shape = arrays[0].shape
    except (AttributeError, KeyError, IndexError, TypeError):
        raise _error.InvalidError(place) from None
    if len(shape) != 2:
        raise _error.InvalidError(_SAME_SHAPE)
    for a in range(1, count):
        if getattr(arrays[a], "shape", None) != shape:
            raise _error.InvalidError(_SAME_SHAPE)
    return count, shape[0], shape[1]


def _is_vector(R):
    return (isinstance(R, _np.ndarray) and R.ndim == 1
            and R.dtype != object)


def _reward_dimensions(R, num_actions, num_states):
    """(actions, rows, columns) that R declares."""
    if _is_vector(R):
        return num_actions, R.shape[0], R.shape[0]
    ndim = getattr(R, "ndim", None)
    if ndim == 2:
        rows, actions = R.shape
        return actions, rows, rows
    if ndim == 3:
        return R.shape
    if ndim not in (None, 1):
        raise _error.InvalidError(_R_SHAPE)
    try:
        length = len(R)
    except TypeError:
        raise _error.InvalidError(_R_SHAPE) from None
    if length == num_actions:
        return _list_dimensions(R, _R_SHAPE)
    if length == num_states:
        return num_actions, length, length
    raise _error.InvalidError(_R_SHAPE)


def isSquare(matrix):
    """True if ``matrix`` (numpy, scipy.sparse or nested sequences) is a
    square 2-D matrix."""
    shape = getattr(matrix, "shape", None)
    if shape is None:
        try:
            shape = _np.array(matrix).shape
        except ValueError:
            return False
    return len(shape) == 2 and shape[0] == shape[1]


def isStochastic(matrix):
    """True if every row of ``matrix`` sums to 1 within ten machine
    epsilons; TypeError if it does not hold numbers."""
    array = _as_numeric(matrix)
    if array.ndim != 2:
        raise TypeError(f"a transition matrix must be 2-D, got shape "
                        f"{array.shape}")
    sums = _np.asarray(array.sum(axis=1), dtype=_np.float64).ravel()
    # not (x <= tol) rather than x > tol: a NaN sum is not stochastic.
    return bool(_np.all(_np.abs(sums - 1.0) <= _ROW_SUM_TOLERANCE))


def isNonNegative(matrix):
    """True if no entry of ``matrix`` is negative (nor NaN)."""
    array = _as_numeric(matrix)
    if _sp.issparse(array):
        # The unstored entries are zeros: only the stored ones can be
        # negative, and comparing the whole sparse matrix would densify it.
        return bool(_np.all(array.data >= 0))
    return bool(_np.all(_np.asarray(array) >= 0))


def checkSquareStochastic(matrix):
    """Raise SquareError, StochasticError or NonNegativeError unless
    ``matrix`` is a square matrix of non-negative entries whose rows sum to
    1; return None."""
    if not isSquare(matrix):
        raise _error.SquareError
    if not isStochastic(matrix):
        raise _error.StochasticError
    if not isNonNegative(matrix):
        raise _error.NonNegativeError


def check(P, R):
    """Raise an error of ``bellman.mdptoolbox.error`` unless P and R
    describe an MDP (see the module's documentation); return None."""
    ndim = getattr(P, "ndim", None)
    if ndim == 3 and getattr(P, "dtype", None) != object:
        num_actions, rows, columns = P.shape
    elif ndim in (None, 1):
        num_actions, rows, columns = _list_dimensions(P, _P_SHAPE)
    else:
        raise _error.InvalidError(_P_SHAPE)
    if num_actions <= 0:
        raise _error.InvalidError("The number of actions in P must be "
                                  "greater than 0.")
    if rows <= 0:
        raise _error.InvalidError("The number of states in P must be "
                                  "greater than 0.")
    actions, reward_rows, reward_columns = _reward_dimensions(
        R, num_actions, rows)
    message = ""
    if reward_rows <= 0:
        message = "The number of states in R must be greater than 0."
    elif actions <= 0:
        message = "The number of actions in R must be greater than 0."
    elif reward_rows != reward_columns:
        message = "The matrix R must be square with respect to states."
    elif reward_rows != rows:
        message = (f"The number of states must agree in P and R: P has "
                   f"{rows}, R {reward_rows}.")
    elif actions != num_actions:
        message = (f"The number of actions must agree in P and R: P has "
                   f"{num_actions}, R {actions}.")
    if message:
        raise _error.InvalidError(message)
    for a in range(num_actions):
        checkSquareStochastic(P[a])


def getSpan(array):
    """The span of ``array``: its largest entry minus its smallest."""
    return array.max() - array.min()
