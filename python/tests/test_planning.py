"""solve(): every planner against a reference written here with numpy."""

import os
import signal
import threading
import time

import numpy as np
import pytest

import bellman
from conftest import optimal_values, random_model


@pytest.mark.parametrize("algorithm", bellman.planners("discounted"))
@pytest.mark.parametrize("gamma", [0.5, 0.9, 0.99])
def test_every_planner_is_within_its_bound_of_the_reference(algorithm, gamma):
    P, R = random_model(30, 3, seed=11, terminal=(29,))
    mdp = bellman.from_arrays(P, R, terminal=[29])
    options = {} if algorithm == "lp" else {"max_iterations": 100000}
    if algorithm in ("value-iteration", "gauss-seidel",
                     "modified-policy-iteration"):
        options["tolerance"] = 1e-9
    solution = bellman.solve(mdp, algorithm, gamma=gamma, **options)
    summary = solution.summary
    assert summary.converged, summary.message
    reference = optimal_values(P, R, gamma, terminal=(29,))
    error = np.max(np.abs(solution.values - reference))
    # The reference itself is within 1e-13 gamma / (1 - gamma) of V*.
    assert error <= summary.value_error_bound + 1e-10, (error, summary)
    assert np.isfinite(summary.value_error_bound)


def test_finite_horizon_is_backward_induction():
    P, R = random_model(10, 3, seed=13)
    solution = bellman.solve(bellman.from_arrays(P, R), "finite-horizon",
                             gamma=0.95, horizon=6)
    # Backward induction written here: V_H = 0, V_t = max_a (r + gamma P V).
    expected = np.einsum("ast,ast->sa", P, R)
    V = np.zeros(10)
    stages = [V]
    for _ in range(6):
        V = (expected + 0.95 * np.einsum("ast,t->sa", P, V)).max(axis=1)
        stages.insert(0, V)
    assert len(solution.stage_values) == 7
    for got, want in zip(solution.stage_values, stages):
        np.testing.assert_allclose(got, want, atol=1e-12)
    np.testing.assert_allclose(solution.values, stages[0], atol=1e-12)


def test_relative_value_iteration_brackets_the_best_gain():
    P, R = random_model(4, 2, seed=17)
    P = 0.5 * P + 0.5 / 4  # every transition possible: unichain, aperiodic
    solution = bellman.solve(bellman.from_arrays(P, R),
                             "relative-value-iteration", tolerance=1e-10)
    # The gain of every deterministic policy, from its stationary
    # distribution: the optimum is the largest.
    expected = np.einsum("ast,ast->sa", P, R)
    best = -np.inf
    for code in range(2 ** 4):
        actions = [(code >> s) & 1 for s in range(4)]
        P_pi = P[actions, np.arange(4)]
        w, vectors = np.linalg.eig(P_pi.T)
        stationary = np.real(vectors[:, np.argmin(np.abs(w - 1))])
        stationary /= stationary.sum()
        best = max(best, stationary @ expected[np.arange(4), actions])
    assert solution.gain_lower - 1e-12 <= best <= solution.gain_upper + 1e-12
    assert solution.gain_upper - solution.gain_lower <= 1e-9


def test_the_two_state_model_by_hand(two_state):
    P, R = two_state
    solution = bellman.solve(bellman.from_arrays(P, R), "policy-iteration",
                             gamma=0.9)
    np.testing.assert_allclose(solution.values, [1.0, 0.0], atol=1e-12)
    assert list(solution.policy) == [0, 0]


@pytest.mark.parametrize("backend", bellman.lp_backends())
def test_lp_planner_on_each_backend(backend, two_state):
    P, R = two_state
    solution = bellman.solve(bellman.from_arrays(P, R), "lp", gamma=0.9,
                             lp_backend=backend)
    assert solution.lp_backend == backend
    assert solution.lp.status == "optimal"
    np.testing.assert_allclose(solution.values, [1.0, 0.0], atol=1e-9)


def test_returned_arrays_are_views_that_keep_the_solution():
    solution = bellman.solve(bellman.load(), tolerance=1e-6)
    values, policy = solution.values, solution.policy
    assert not values.flags.writeable and not values.flags.owndata
    del solution
    assert values.shape == (64,) and policy.shape == (64,)
    assert values[63] == 0.0  # the goal is terminal


@pytest.mark.parametrize("options, pattern", [
    ({"algorithm": "simulated-annealing"}, r"unknown algorithm"),
    ({"algorithm": "value-iteration", "evaluation_sweeps": 5},
     r"evaluation_sweeps does not apply to algorithm 'value-iteration'; it "
     r"applies to modified-policy-iteration"),
    ({"algorithm": "lp", "tolerance": 1e-6}, r"tolerance does not apply"),
    ({"algorithm": "value-iteration", "lp_backend": "glpk"},
     r"lp_backend does not apply"),
    ({"algorithm": "lp", "lp_backend": "cplex"}, r"cplex"),
    ({"algorithm": "value-iteration", "lp_method": "barrier"},
     r"lp_method does not apply to algorithm 'value-iteration'"),
    ({"algorithm": "lp", "lp_iteration_limit": -1},
     r"lp_iteration_limit must be >= 0"),
    ({"algorithm": "lp", "lp_time_limit": float("nan")},
     r"lp_time_limit must be >= 0"),
    ({"algorithm": "lp", "lp_method": "guess"}, r"LP method"),
    ({"algorithm": "value-iteration", "max_iterations": 2.0},
     r"max_iterations takes an integer"),
    ({"algorithm": 7}, r"algorithm takes a name"),
    ({"gamma": 1.5}, r"gamma must be in \[0, 1\], got 1\.5"),
    ({"algorithm": "finite-horizon"}, r"needs a horizon"),
    ({"algorithm": "value-iteration", "horizon": 3},
     r"horizon does not apply to algorithm 'value-iteration'"),
    ({"algorithm": "relative-value-iteration", "gamma": 0.9},
     r"gamma does not apply"),
    ({"tolerance": -1.0}, r"tolerance must be a positive number"),
    ({"epsilon": float("nan")}, r"epsilon must be a number >= 0"),
    ({"threads": -1}, r"threads must be at least 0"),
    ({"algorithm": "policy-iteration", "initial_policy": [7] * 64},
     r"action 7"),
])
def test_bad_options_raise_value_error(options, pattern):
    with pytest.raises(ValueError, match=pattern):
        bellman.solve(bellman.load(), **options)


def slow_model():
    """A random 300 x 300 lake: value iteration to 1e-300 at gamma close to
    1 runs for minutes unless interrupted."""
    return bellman.load(random_size=300, hole_probability=0.1)


def test_ctrl_c_interrupts_a_long_solve():
    mdp = slow_model()
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        bellman.solve(mdp, gamma=0.999999, tolerance=1e-300,
                      max_iterations=10**9)
    timer.join()
    assert time.monotonic() - started < 10


def test_ctrl_c_interrupts_policy_gradient_and_learning():
    lake = bellman.load(world="frozenlake8x8")
    for run in (lambda: bellman.pg(lake, iterations=10**8, exact_every=0),
                lambda: bellman.learn(lake, steps=10**12, curve_points=0)):
        timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
        timer.start()
        started = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            run()
        timer.join()
        assert time.monotonic() - started < 10


def test_the_gil_is_released_while_solving():
    mdp = slow_model()
    done = threading.Event()
    ticks = 0

    def count():
        nonlocal ticks
        while not done.is_set():
            ticks += 1
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    bellman.solve(mdp, gamma=0.99, tolerance=1e-8, max_iterations=300)
    done.set()
    counter.join()
    # 300 sweeps of 90,000 states take well over 50 ms; a held GIL would
    # leave the counter at its first tick or two.
    assert ticks > 10
