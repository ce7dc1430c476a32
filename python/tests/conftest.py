"""Shared models and an independent reference for the module's tests."""

import pathlib

import numpy as np
import pytest

import bellman


def random_model(num_states, num_actions, seed, terminal=()):
    """A random dense model: each row reaches 1 to 3 states with random
    probabilities; rewards r(s,a,s') uniform in [-1, 1]."""
    rng = np.random.default_rng(seed)
    P = np.zeros((num_actions, num_states, num_states))
    for a in range(num_actions):
        for s in range(num_states):
            if s in terminal:
                P[a, s, s] = 1.0
                continue
            targets = rng.choice(num_states, size=rng.integers(1, 4),
                                 replace=False)
            weights = rng.random(len(targets)) + 0.1
            P[a, s, targets] = weights / weights.sum()
    R = rng.uniform(-1, 1, size=(num_actions, num_states, num_states))
    for s in terminal:
        R[:, s, :] = 0.0
    return P, R


def optimal_values(P, R, gamma, terminal=(), tolerance=1e-13):
    """V* by value iteration written here with numpy, sharing nothing with
    the module: Q = sum_s' P (R + gamma V), V = max_a Q, until the sup-norm
    change is below `tolerance` (then ||V - V*|| <= tolerance gamma/(1-gamma)).
    Terminal states keep V = 0."""
    num_actions, num_states, _ = P.shape
    expected = np.einsum("ast,ast->sa", P, R)
    keep = np.ones(num_states)
    keep[list(terminal)] = 0.0
    V = np.zeros(num_states)
    while True:
        Q = expected + gamma * np.einsum("ast,t->sa", P, V)
        updated = Q.max(axis=1) * keep
        if np.max(np.abs(updated - V)) < tolerance:
            return updated
        V = updated


@pytest.fixture
def two_state():
    """walk from 0 reaches 1 paying 1 (then 1 is absorbing at 0 reward);
    rest stays in 0 paying 0. V*(0) = 1 for any gamma, V*(1) = 0."""
    P = np.array([[[0.0, 1.0], [0.0, 1.0]],
                  [[1.0, 0.0], [0.0, 1.0]]])
    R = np.array([[[0.0, 1.0], [0.0, 0.0]],
                  [[0.0, 0.0], [0.0, 0.0]]])
    return P, R


def cli():
    """The build tree's `bellman`, beside the package (build/python), for
    tests that compare with the command's own output; they are skipped where
    the package is installed without it."""
    path = pathlib.Path(bellman.__file__).resolve().parents[2] / "tools" / \
        "bellman"
    if not path.exists():
        pytest.skip("no bellman command beside the package")
    return str(path)
