"""Example MDPs, as pymdptoolbox's ``example`` module makes them.

``forest(S, r1, r2, p, is_sparse)`` is the forest management problem (action
0 waits, 1 cuts; a fire with probability p sends the forest back to state
0); ``rand(S, A, is_sparse, mask)`` a random MDP; ``small()`` a two-state,
two-action one. Shapes, dtypes and sparse formats are pymdptoolbox's: dense
P is (A, S, S); ``forest``'s R is (S, A), ``rand``'s (A, S, S); with
``is_sparse`` P (and ``rand``'s R) is a list of scipy.sparse CSR matrices.
``rand`` draws from numpy's global random state in pymdptoolbox's order, so
``numpy.random.seed(k)`` gives the arrays pymdptoolbox gives for that seed
(a mask is read, not modified, and a sparse mask means its dense pattern).
"""

import numpy as _np
import scipy.sparse as _sp


def forest(S=3, r1=4, r2=2, p=0.1, is_sparse=False):
    """The forest management MDP: P (A=2, S, S) and R (S, 2).

    Waiting (action 0) ages the forest by one state (the oldest stays) with
    probability 1 - p, and a fire (probability p) sends it to state 0;
    cutting (action 1) always returns it to state 0. Waiting in the oldest
    state pays r1; cutting pays 1 in states 1 .. S-2, r2 in the oldest and 0
    in state 0. With ``is_sparse`` P is a list of two CSR matrices (the
    second of integers).
    """
    assert S > 1, "The number of states S must be greater than 1."
    assert (r1 > 0) and (r2 > 0), "The rewards must be non-negative."
    assert 0 <= p <= 1, "The probability p must be in [0; 1]."
    states = _np.arange(S)
    older = _np.minimum(states + 1, S - 1)
    if is_sparse:
        # Each row of "wait" stores the fire (column 0) and the ageing.
        indptr = _np.arange(0, 2 * S + 1, 2)
        indices = _np.column_stack((_np.zeros(S, dtype=int), older)).ravel()
        data = _np.tile([p, 1 - p], S)
        wait = _sp.csr_matrix((data, indices, indptr), shape=(S, S))
        cut = _sp.csr_matrix((_np.ones(S, dtype=int), _np.zeros(S, dtype=int),
                              _np.arange(S + 1)), shape=(S, S))
        P = [wait, cut]
    else:
        P = _np.zeros((2, S, S))
        P[0, states, older] = 1 - p
        P[0, :, 0] = p
        P[1, :, 0] = 1
    R = _np.zeros((S, 2))
    R[S - 1, 0] = r1
    R[1:, 1] = 1
    R[S - 1, 1] = r2
    return P, R


def _mask_rows(mask, S, A):
    """A function (action, state) -> the mask's row, from a private dense
    copy of the mask (pymdptoolbox's fix of an empty row then stays in the
    copy, as it stayed in its mask, for the later actions)."""
    if mask is None:
        return None
    dense = _np.array(mask.toarray() if _sp.issparse(mask) else mask)
    if dense.shape == (A, S, S):
        return lambda action, state: dense[action, state]
    return lambda action, state: dense[state]


def _random_pattern(S, threshold):
    """A random 0/1 row: 1 where a uniform draw exceeds `threshold`."""
    return (_np.random.random(S) > threshold).astype(_np.float64)


def _filled_row(row, S):
    """`row`, with one random column set to 1 where it has none."""
    if row.sum() == 0:
        row[_np.random.randint(0, S)] = 1
    return row


def _rand_dense(S, A, mask_row):
    P = _np.zeros((A, S, S))
    R = _np.zeros((A, S, S))
    for action in range(A):
        for state in range(S):
            if mask_row is None:
                draws = _np.random.random(S)
                m = (draws > _np.random.random()).astype(_np.float64)
            else:
                m = mask_row(action, state)
            m = _filled_row(m, S)
            weights = m * _np.random.random(S)
            P[action, state] = weights / weights.sum()
            R[action, state] = m * (2 * _np.random.random(S) - 1)
    return P, R


def _rand_sparse(S, A, mask_row):
    P, R = [], []
    for action in range(A):
        indptr = [0]
        columns, probabilities, rewards = [], [], []
        for state in range(S):
            if mask_row is None:
                m = _random_pattern(S, 2 / 3.0)
            else:
                m = mask_row(action, state)
            m = _filled_row(m, S)
            stored = _np.flatnonzero(m)
            weights = _np.random.random(len(stored))
            probabilities.append(weights / weights.sum())
            rewards.append(2 * _np.random.random(len(stored)) - 1)
            columns.append(stored)
            indptr.append(indptr[-1] + len(stored))
        indices = _np.concatenate(columns)
        P.append(_sp.csr_matrix((_np.concatenate(probabilities), indices,
                                 indptr), shape=(S, S)))
        R.append(_sp.csr_matrix((_np.concatenate(rewards), indices, indptr),
                                shape=(S, S)))
    return P, R


def rand(S, A, is_sparse=False, mask=None):
    """A random MDP: P (A, S, S) with random rows, R (A, S, S) uniform in
    [-1, 1] where P is positive.

    Without a mask each row reaches a random subset of the states (each
    state with a random probability, at least one); ``mask`` ((S, S) or
    (A, S, S), 0 or 1) fixes the reachable states instead. With
    ``is_sparse`` P and R are lists of A CSR matrices.
    """
    assert S > 1, "The number of states S must be greater than 1."
    assert A > 1, "The number of actions A must be greater than 1."
    if mask is not None:
        try:
            assert mask.shape in ((S, S), (A, S, S)), (
                "'mask' must have dimensions S×S or A×S×S.")
        except AttributeError:
            raise TypeError(
                "'mask' must be a numpy array or matrix.") from None
    mask_row = _mask_rows(mask, S, A)
    if is_sparse:
        return _rand_sparse(S, A, mask_row)
    return _rand_dense(S, A, mask_row)


def small():
    """The two-state, two-action MDP of pymdptoolbox's examples: P (2, 2, 2)
    of floats and R (S=2, A=2) of integers."""
    P = _np.array([[[0.5, 0.5], [0.8, 0.2]], [[0, 1], [0.1, 0.9]]])
    R = _np.array([[5, 10], [-1, 2]])
    return P, R
