"""Models from numpy, scipy, Gymnasium and the command line's sources.

Every input is checked as the C++ builder checks a model file: indices in
range, probabilities in [0, 1], rewards finite, and each row of a non-terminal
state summing to 1 within ``row_sum_tolerance``. A failure raises ValueError
naming the place: ``P: state 3, action 1: probabilities sum to 0.9, not 1``.
"""

import json
import math
import numbers
import warnings

import numpy as np
import scipy.sparse

from bellman import _arguments as arguments
from bellman import _bellman


def worlds():
    """The built-in worlds' names, as ``load(world=...)`` takes them."""
    return _bellman._world_names()


def load(**options):
    """A model from one of the command line's sources, chosen by keyword.

    ``load()`` is the course's 8x8 lake; ``load(world="frozenlake4x4")``,
    ``load(map="lake.txt")``, ``load(random_size=32, hole_probability=0.1)``,
    ``load(mdp="model.json")`` (also ``.mdp``, ``.pomdp`` and ``.csv``),
    ``load(gym="P.json")``. Each source's options are the command line's with
    ``_`` for ``-`` (``success_probability=1/3``, ``holes_terminal=True``); one
    that does not apply raises ValueError. What the reader warns of (a POMDP's
    observations ignored) comes as a UserWarning; ``read_model`` also gives
    the discount a file declares.
    """
    return read_model(**options)[0]


def read_model(**options):
    """``load``'s model with the discount its file declares (None where the
    source declares none): (mdp, discount)."""
    mdp, discount, messages = _bellman._load_model(options)
    for message in messages:
        warnings.warn(message, stacklevel=3)
    return mdp, discount


def _csr_rows(P, name):
    """The transition matrices of ``P`` as one scipy CSR matrix per action:
    P is a (A, S, S) array or a sequence of A (S, S) matrices, dense or
    scipy.sparse."""
    if scipy.sparse.issparse(P):
        raise ValueError(f"{name}: give one sparse (S, S) matrix per action, "
                         f"not one sparse matrix of shape {P.shape}")
    if isinstance(P, np.ndarray) or not _is_sequence(P):
        dense = arguments.real_array(P, name)
        if dense.ndim != 3 or dense.shape[1] != dense.shape[2]:
            raise ValueError(f"{name} must have shape (A, S, S), got "
                             f"{dense.shape}")
        matrices = list(dense)
    else:
        matrices = list(P)
    if not matrices:
        raise ValueError(f"{name} has no actions")
    rows = []
    for a, matrix in enumerate(matrices):
        if scipy.sparse.issparse(matrix):
            if matrix.dtype == bool or not (
                    np.issubdtype(matrix.dtype, np.floating)
                    or np.issubdtype(matrix.dtype, np.integer)):
                raise ValueError(f"{name}[{a}] must hold real numbers, got "
                                 f"dtype {matrix.dtype}")
            csr = scipy.sparse.csr_matrix(matrix)
        else:
            dense = arguments.real_array(matrix, f"{name}[{a}]")
            if dense.ndim != 2:
                raise ValueError(f"{name}[{a}] must have shape (S, S), got "
                                 f"{dense.shape}")
            csr = scipy.sparse.csr_matrix(dense)
        if csr.shape[0] != csr.shape[1]:
            raise ValueError(f"{name}[{a}] must be square, (S, S), got "
                             f"{csr.shape}")
        if rows and csr.shape != rows[0].shape:
            raise ValueError(f"{name}[{a}] has shape {csr.shape}, "
                             f"{name}[0] {rows[0].shape}")
        csr.sum_duplicates()
        rows.append(csr)
    return rows


def _is_sequence(value):
    return isinstance(value, (list, tuple))


def _entry_rewards(R, rows, name):
    """The reward of each stored transition, aligned with ``rows``, from R of
    shape (S, A) (r(s,a)), (S,) (r(s), every action), or (A, S, S)
    (r(s,a,s'), dense or one scipy.sparse matrix per action)."""
    num_actions = len(rows)
    num_states = rows[0].shape[0]
    per_action = _is_sequence(R) and any(scipy.sparse.issparse(m) for m in R)
    if not per_action:
        R = arguments.real_array(R, name)
    rewards = []
    for a, csr in enumerate(rows):
        states = np.repeat(np.arange(num_states), np.diff(csr.indptr))
        if per_action:
            if len(R) != num_actions:
                raise ValueError(f"{name} has {len(R)} matrices for "
                                 f"{num_actions} actions")
            matrix = scipy.sparse.csr_matrix(R[a])
            if matrix.shape != (num_states, num_states):
                raise ValueError(f"{name}[{a}] must have shape "
                                 f"{(num_states, num_states)}, got "
                                 f"{matrix.shape}")
            entries = np.asarray(matrix[states, csr.indices],
                                 dtype=np.float64).ravel()
        elif R.shape == (num_states, num_actions):
            entries = R[states, a]
        elif R.shape == (num_states,):
            entries = R[states]
        elif R.shape == (num_actions, num_states, num_states):
            entries = R[a][states, csr.indices]
        else:
            raise ValueError(
                f"{name} must have shape (S, A) = {(num_states, num_actions)}, "
                f"(S,) = {(num_states,)} or (A, S, S) = "
                f"{(num_actions, num_states, num_states)}, got {R.shape}")
        rewards.append(np.ascontiguousarray(entries, dtype=np.float64))
    return rewards


def _names(names, count, what):
    if names is None:
        return []
    names = [str(name) for name in names]
    if len(names) != count:
        raise ValueError(f"{len(names)} {what} names for {count} {what}s")
    return names


def _states(states, num_states, what):
    if states is None:
        return []
    result = []
    for s in np.atleast_1d(np.asarray(states)).ravel():
        if isinstance(s, (bool, np.bool_)) or not isinstance(
                s, (numbers.Integral, np.integer)):
            raise ValueError(f"{what} states must be integers, got {s!r}")
        if not 0 <= s < num_states:
            raise ValueError(f"{what} state {int(s)} out of range [0, "
                             f"{num_states})")
        result.append(int(s))
    return result


def from_arrays(P, R, *, terminal=None, start=None, state_names=None,
                action_names=None, row_sum_tolerance=1e-9):
    """A model from pymdptoolbox-style arrays.

    P: transition probabilities P[a][s][s'], a (A, S, S) array or a sequence
    of A (S, S) matrices, numpy or scipy.sparse. R: rewards, (S, A) for
    r(s,a), (S,) for r(s) under every action, or (A, S, S) for r(s,a,s')
    (dense, or one scipy.sparse matrix per action). ``terminal``: states
    whose value is 0 by definition (their rows may be empty or an absorbing
    self-loop paying 0). ``start``: the distribution rho (default: state 0).
    """
    rows = _csr_rows(P, "P")
    num_states = rows[0].shape[0]
    rewards = _entry_rewards(R, rows, "R")
    actions = [
        _bellman._ActionRows(csr.indptr, csr.indices,
                             np.asarray(csr.data, dtype=np.float64), reward)
        for csr, reward in zip(rows, rewards)
    ]
    if start is not None:
        start = arguments.real_array(start, "start")
    return _bellman._build_from_rows(
        num_states, actions, _states(terminal, num_states, "terminal"), start,
        _names(state_names, num_states, "state"),
        _names(action_names, len(rows), "action"),
        arguments.real(row_sum_tolerance, "row_sum_tolerance"), "P")


def from_transitions(num_states, num_actions, transitions, *, terminal=None,
                     start=None, state_names=None, action_names=None,
                     row_sum_tolerance=1e-9):
    """A model from the rows (s, a, s', p, r) of Bellman's JSON format, as an
    (N, 5) array or a list of 5-tuples, in any order; outcomes of the same
    (s, a, s') merge as in the format (docs: 'MDP files')."""
    num_states = arguments.integer(num_states, "num_states")
    num_actions = arguments.integer(num_actions, "num_actions")
    table = arguments.real_array(transitions, "transitions")
    if table.ndim != 2 or table.shape[1] != 5:
        raise ValueError(f"transitions must have shape (N, 5): rows of s, a, "
                         f"s', p, r; got {table.shape}")
    for column, what in ((0, "state"), (1, "action"), (2, "next state")):
        values = table[:, column]
        whole = np.isfinite(values) & (values == np.floor(values))
        if not whole.all():
            k = int(np.argmin(whole))
            raise ValueError(f"transitions[{k}]: {what} {values[k]!r} is not "
                             f"an integer")
    document = {
        "states": int(num_states),
        "actions": int(num_actions),
        "transitions": table.tolist(),
    }
    if terminal is not None:
        document["terminal"] = _states(terminal, num_states, "terminal")
    if start is not None:
        document["start"] = arguments.real_array(start, "start").tolist()
    if state_names is not None:
        document["state_names"] = _names(state_names, num_states, "state")
    if action_names is not None:
        document["action_names"] = _names(action_names, num_actions, "action")
    return _bellman._parse_mdp_json(
        json.dumps(document), "transitions",
        arguments.real(row_sum_tolerance, "row_sum_tolerance"))


def _table_key(key):
    if isinstance(key, (numbers.Integral, np.integer)) and not isinstance(
            key, (bool, np.bool_)):
        return str(int(key))
    return str(key)


def _plain_number(value, place, what):
    if isinstance(value, (bool, np.bool_)) or not isinstance(
            value, (numbers.Real, np.number)):
        raise ValueError(f"{place}: {what} must be a number, got {value!r}")
    number = float(value)
    if not math.isfinite(number):
        raise ValueError(f"{place}: {what} {number} is not finite")
    return number


def from_gym(environment_or_table, *, row_sum_tolerance=1e-9):
    """A model from a Gymnasium environment (its ``env.unwrapped.P``) or such
    a table: P[s][a] lists the outcomes (p, s', r, terminated). Keys may be
    Python or numpy integers. ``terminated`` is a property of the transition,
    as Gymnasium backs it up (docs: 'Gymnasium tables')."""
    table = environment_or_table
    unwrapped = getattr(table, "unwrapped", None)
    if unwrapped is not None and hasattr(unwrapped, "P"):
        table = unwrapped.P
    if not isinstance(table, dict):
        raise ValueError("expected a Gymnasium environment or its P table (a "
                         f"dict of dicts), got {type(table).__name__}")
    plain = {}
    for s, actions in table.items():
        if not isinstance(actions, dict):
            raise ValueError(f"P[{s}] must be a dict of actions, got "
                             f"{type(actions).__name__}")
        plain_actions = {}
        for a, outcomes in actions.items():
            if not _is_sequence(outcomes):
                raise ValueError(f"P[{s}][{a}] must be a list of outcomes "
                                 f"(p, s', r, terminated), got "
                                 f"{type(outcomes).__name__}")
            plain_outcomes = []
            for k, outcome in enumerate(outcomes):
                place = f"P[{s}][{a}][{k}]"
                if not _is_sequence(outcome) or len(outcome) != 4:
                    raise ValueError(f"{place} must be (p, s', r, "
                                     f"terminated), got {outcome!r}")
                p, next_state, reward, terminated = outcome
                if isinstance(next_state, (bool, np.bool_)) or not isinstance(
                        next_state, (numbers.Integral, np.integer)):
                    raise ValueError(f"{place}: next state must be an "
                                     f"integer, got {next_state!r}")
                # As the JSON reader: 2 or "no" taken as true would be a
                # different model, silently.
                if not isinstance(terminated, (bool, np.bool_)):
                    raise ValueError(f"{place}: terminated must be True or "
                                     f"False, got {terminated!r}")
                plain_outcomes.append([
                    _plain_number(p, place, "probability"),
                    int(next_state),
                    _plain_number(reward, place, "reward"),
                    bool(terminated),
                ])
            plain_actions[_table_key(a)] = plain_outcomes
        plain[_table_key(s)] = plain_actions
    return _bellman._parse_gym_json(json.dumps(plain), "Gymnasium table",
                                    arguments.real(row_sum_tolerance,
                                                   "row_sum_tolerance"))


def transition_matrices(mdp):
    """P as one scipy.sparse CSR (S, S) matrix per action, sharing the
    model's probability and next-state arrays (read-only). A terminal state's
    rows are empty: its value is 0 by definition."""
    S = mdp.num_states
    offsets = mdp.row_offsets
    matrices = []
    for a in range(mdp.num_actions):
        begin, end = offsets[a * S], offsets[(a + 1) * S]
        indptr = np.asarray(offsets[a * S:(a + 1) * S + 1]) - begin
        # The constructor copies even with copy=False; the arrays set on an
        # empty matrix are kept as they are (already canonical: sorted, no
        # duplicates, 32-bit indices).
        matrix = scipy.sparse.csr_matrix((S, S), dtype=np.float64)
        matrix.data = mdp.probabilities[begin:end]
        matrix.indices = mdp.next_states[begin:end]
        matrix.indptr = indptr
        matrices.append(matrix)
    return matrices
