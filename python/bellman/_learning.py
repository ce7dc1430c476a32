"""Inverse RL, policy evaluation, policy gradient, simulation, model-free
control and the course study's report."""

import os
import pathlib

import numpy as np

from bellman import _arguments as arguments
from bellman import _bellman


def evaluation_methods():
    """The evaluation methods' names, as ``evaluate``'s ``method`` takes
    them."""
    return _bellman._evaluation_methods()


def _policy_array(policy):
    array = np.asarray(policy)
    if array.ndim == 1 and not np.issubdtype(array.dtype, np.integer):
        raise ValueError("a deterministic policy holds one integer action per "
                         f"state, got dtype {array.dtype}")
    return array


# evaluate()'s tuning options: their checks, by name.
_TUNING = {
    "nu": arguments.text,
    "horizon": arguments.bounded_integer,
    "buffer_size": lambda value, name: arguments.bounded_integer(
        value, name, -2**63, 2**63 - 1),
    "batch": arguments.bounded_integer,
    "step_size": arguments.real,
    "step_schedule": arguments.text,
    "step_decay": arguments.real,
    "loss": arguments.text,
    "loss_scale": arguments.real,
    "tolerance": arguments.real,
    "max_outer_iterations": arguments.bounded_integer,
    "ridge": arguments.real,
}


def evaluate(mdp, policy, method="exact", *, gamma=0.9, features=None,
             samples=None, seed=None, expected=False, **tuning):
    """V^pi of ``policy`` (an (S,) array of actions, or (S, A) of
    probabilities) by any method of ``evaluation_methods()``: computed
    exactly, or learned by TD with features ``features`` ("tabular",
    "poly:3", "rbf:4", "file:f.txt", "nn:16") from ``samples`` transitions
    drawn with ``seed``; ``expected=True`` has the batch methods learn from
    the model's expected transitions instead.

    The rest of ``bellman evaluate``'s options, as keywords: where samples
    come from, ``nu`` ("uniform", "on-policy", "replay") with ``horizon``
    and ``buffer_size``; online TD's ``batch``, ``step_size``,
    ``step_schedule`` ("constant", "decaying") and ``step_decay``; fitted
    TD's ``loss`` ("squared", "huber", "soft-l1"), ``loss_scale``,
    ``tolerance`` and ``max_outer_iterations``; LSTD's ``ridge``. An option
    the method does not read raises ValueError, as on the command line."""
    a = arguments
    checked = {}
    for name, value in tuning.items():
        if name not in _TUNING:
            raise ValueError(f"evaluate takes no option {name}; it takes "
                             f"{', '.join(sorted(_TUNING))}")
        checked[name] = _TUNING[name](value, name)
    return _bellman._evaluate(
        a.model(mdp), _policy_array(policy), a.text(method, "method"),
        a.real(gamma, "gamma"), a.optional(a.text, features, "features"),
        a.optional(lambda value, name: a.bounded_integer(
            value, name, -2**63, 2**63 - 1), samples, "samples"),
        a.optional(a.seed, seed, "seed"), a.flag(expected, "expected"),
        checked)


def irl(mdp, expert, *, gamma=0.9, rmax=1.0, l1=0.5, formulation="auto",
        lp_backend=None, lp_method=None, lp_iteration_limit=None,
        lp_time_limit=None):
    """A reward R(s) under which the deterministic policy ``expert`` is
    optimal, by Ng & Russell's LP (docs/irl.md) with penalty ``l1`` on
    ||R||_1 and |R(s)| <= ``rmax``; ``formulation`` "dense" (the course's),
    "sparse" or "auto". The ``lp_*`` options are ``solve``'s."""
    a = arguments
    return _bellman._irl(
        a.model(mdp), _policy_array(expert), a.real(gamma, "gamma"),
        a.real(rmax, "rmax"), a.real(l1, "l1"),
        a.text(formulation, "formulation"),
        a.optional(a.text, lp_backend, "lp_backend"),
        a.optional(a.text, lp_method, "lp_method"),
        a.optional(a.bounded_integer, lp_iteration_limit,
                   "lp_iteration_limit"),
        a.optional(a.real, lp_time_limit, "lp_time_limit"))


def irl_threshold(mdp, expert, *, gamma=0.9, rmax=1.0, formulation="auto",
                  lp_backend=None, lp_method=None, lp_iteration_limit=None,
                  lp_time_limit=None):
    """The l1 weight above which ``irl``'s answer is R = 0; the options are
    ``irl``'s."""
    a = arguments
    threshold = _bellman._irl_threshold(
        a.model(mdp), _policy_array(expert), a.real(gamma, "gamma"),
        a.real(rmax, "rmax"), a.text(formulation, "formulation"),
        a.optional(a.text, lp_backend, "lp_backend"),
        a.optional(a.text, lp_method, "lp_method"),
        a.optional(a.bounded_integer, lp_iteration_limit,
                   "lp_iteration_limit"),
        a.optional(a.real, lp_time_limit, "lp_time_limit"))
    if not np.isfinite(threshold):
        raise ValueError("no l1 threshold found: the LP did not solve")
    return threshold


def irl_path(mdp, expert, l1_values=None, *, points=12, **options):
    """IRL along the l1 path: one ``irl`` result per value of ``l1_values``,
    by default ``points`` values evenly from 0 to ``irl_threshold``. Returns
    (l1_values, results)."""
    if l1_values is None:
        threshold_options = {key: value for key, value in options.items()
                             if key != "l1"}
        l1_values = np.linspace(
            0.0, irl_threshold(mdp, expert, **threshold_options), points)
    l1_values = np.asarray(l1_values, dtype=np.float64)
    return l1_values, [irl(mdp, expert, l1=l1, **options) for l1 in l1_values]


def pg(mdp, *, horizon=100, gamma=1.0, episodes=40, iterations=12000,
       step_size=0.1, step_decay=0.0, estimator="baseline", baseline="exact",
       ascent="natural", probability_floor=0.02, step_limit=0.3,
       exact_every=100, seed=1, initial_theta=None, state_baseline=None):
    """Policy gradient, as ``bellman pg`` trains: a softmax policy (one
    parameter per state and action) from ``initial_theta`` ((S, A); default
    0, the uniform policy) by ``iterations`` gradient steps over a
    ``horizon``, each from ``episodes`` sampled episodes (seeded).

    ``estimator``: "full-return", "reward-to-go" or "baseline" (the course's
    eq. 3, 5 and 10); ``baseline`` of eq. 10: "exact" (V_t of the current
    policy), "td" (LSTD on the previous step's episodes), "none", or
    "state-values" with ``state_baseline`` (S values, fixed). ``ascent``:
    "plain", "per-visit" or "natural" (which divides by max(pi(a|s),
    ``probability_floor``)). Step n ascends by step_size / (1 + step_decay
    n), each parameter by at most ``step_limit`` (0: no limit). The curve's
    exact J is computed every ``exact_every`` steps (0: never).

    Returns ``theta`` and ``policy`` ((S, A) views), the learned policy's
    ``exact_objective``, the finite-horizon ``optimum`` and the ``gap``, the
    ``learning_curve`` (a structured array) and the ``summary``. A step size
    that makes theta overflow raises ValueError, as the command exits. The
    GIL is released; Ctrl-C stops it (KeyboardInterrupt)."""
    a = arguments
    if initial_theta is not None:
        initial_theta = a.real_array(initial_theta, "initial_theta")
    if state_baseline is not None:
        state_baseline = a.real_array(state_baseline, "state_baseline")
    result = _bellman._pg(
        a.model(mdp), a.bounded_integer(horizon, "horizon"),
        a.real(gamma, "gamma"), a.bounded_integer(episodes, "episodes"),
        a.bounded_integer(iterations, "iterations"),
        a.real(step_size, "step_size"), a.real(step_decay, "step_decay"),
        a.text(estimator, "estimator"), a.text(baseline, "baseline"),
        a.text(ascent, "ascent"),
        a.real(probability_floor, "probability_floor"),
        a.real(step_limit, "step_limit"),
        a.bounded_integer(exact_every, "exact_every"), a.seed(seed),
        initial_theta, state_baseline)
    if not result.summary.converged:
        summary = result.summary
        raise ValueError(f"{summary.algorithm} {summary.message} (step_size "
                         f"{step_size}, step_limit {step_limit})")
    return result


def pg_check(mdp, *, horizon=100, gamma=1.0, episodes=1000, baseline="exact",
             seed=1):
    """``bellman pg --check``: the three estimators of the policy gradient
    at the uniform policy (theta = 0), each on the same ``episodes`` sampled
    episodes, against the exact gradient; ``baseline`` ("exact", "td",
    "none") is eq. 10's. Returns an object with ``exact_gradient`` ((S, A)
    view), ``exact_objective``, ``exact_gradient_norm``, ``estimators`` and,
    per estimator name, ``estimate(name)``, ``error_norm(name)``,
    ``relative_error(name)`` and ``total_variance(name)``."""
    a = arguments
    return _bellman._pg_check(
        a.model(mdp), a.bounded_integer(horizon, "horizon"),
        a.real(gamma, "gamma"), a.bounded_integer(episodes, "episodes"),
        a.text(baseline, "baseline"), a.seed(seed))


def pg_names():
    """The names ``pg`` takes: (estimators, baselines, ascents)."""
    return _bellman._pg_names()


def simulate(mdp, policy=None, *, gamma=0.9, episodes=1000, max_steps=1000,
             confidence=0.95, seed=1):
    """Monte-Carlo episodes of ``policy`` ((S,) actions or (S, A)
    probabilities; default the optimal policy by value iteration at
    ``gamma``) from the start distribution, as ``bellman simulate`` runs
    them: the success rate (episodes entering a goal, or a terminal state
    where the model declares no goals, within ``max_steps``) and the mean
    discounted return, each with its ``confidence`` interval, against the
    exact values from the model."""
    a = arguments
    if policy is not None:
        policy = _policy_array(policy)
    return _bellman._simulate(
        a.model(mdp), policy, a.real(gamma, "gamma"),
        a.bounded_integer(episodes, "episodes", 2, 2**31),
        a.bounded_integer(max_steps, "max_steps", 1),
        a.real(confidence, "confidence"), a.seed(seed))


def control_methods():
    """The methods ``learn`` takes."""
    return _bellman._control_methods()


def learn(mdp, method="q-learning", *, gamma=0.9, steps=1000000,
          max_episode_steps=100, start="rho", initial_q=0.0, seed=1,
          curve_points=50, epsilon_decay="linear", epsilon_start=1.0,
          epsilon_end=0.1, epsilon_steps=None, learning_rate="visits",
          alpha=1.0, alpha_power=0.8, alpha_offset=0.0):
    """Model-free control, as ``bellman learn``: Q learned from ``steps``
    sampled transitions by ``method`` (``control_methods()``: Q-learning,
    SARSA, expected SARSA) acting epsilon-greedily, with episodes starting
    at ``start`` ("rho" or "exploring"). Exploration: ``epsilon_decay``
    "constant", "linear" or "exponential" from ``epsilon_start`` to
    ``epsilon_end`` over ``epsilon_steps`` (default half the run); the rate
    ``learning_rate`` "constant" (alpha), "visits" (alpha / (n(s,a) +
    offset)^power) or "steps" (alpha / (t + offset)^power).

    Returns ``q``, ``visits`` and ``optimal_q`` ((S, A) views; Q* from
    planning), the greedy ``policy`` and its exact ``greedy_value``, the
    ``curve`` (structured: step, epsilon, greedy_value, q_error) and the
    ``summary``. The GIL is released; Ctrl-C stops it."""
    a = arguments
    return _bellman._learn(
        a.model(mdp), a.text(method, "method"), a.real(gamma, "gamma"),
        a.bounded_integer(steps, "steps", 1, 2**62),
        a.bounded_integer(max_episode_steps, "max_episode_steps", 1),
        a.text(start, "start"), a.real(initial_q, "initial_q"), a.seed(seed),
        a.bounded_integer(curve_points, "curve_points", 0),
        a.text(epsilon_decay, "epsilon_decay"),
        a.real(epsilon_start, "epsilon_start"),
        a.real(epsilon_end, "epsilon_end"),
        0.0 if epsilon_steps is None else a.real(epsilon_steps,
                                                 "epsilon_steps"),
        a.text(learning_rate, "learning_rate"), a.real(alpha, "alpha"),
        a.real(alpha_power, "alpha_power"),
        a.real(alpha_offset, "alpha_offset"))


def report(mdp, out="bellman-report", *, name="model", gamma=0.9, seed=1,
           pg_iterations=12000, pictures="png", threads=0):
    """The course study of ``mdp``, written as ``bellman report`` writes it:
    the folder ``out`` gets report.md, the same as report.html, every
    number in results.json and the pictures (``pictures`` "png" or "svg").
    Planning by every planner, inverse RL on every LP backend with its l1
    path, TD evaluation against the exact V^pi, and policy gradient
    (``pg_iterations`` steps per estimator; fewer for a quick look), at
    discount ``gamma`` with samples seeded by ``seed``; ``name`` heads the
    report. A report already in ``out`` is replaced, anything else there is
    refused (ValueError), and an error or Ctrl-C leaves no half-written
    folder. Returns the folder's path."""
    a = arguments
    if isinstance(out, os.PathLike):
        out = os.fspath(out)
    folder = _bellman._report(
        a.model(mdp), a.text(out, "out"), a.text(name, "name"),
        a.real(gamma, "gamma"), a.seed(seed),
        a.bounded_integer(pg_iterations, "pg_iterations", 1),
        a.text(pictures, "pictures"),
        a.bounded_integer(threads, "threads", 0))
    return pathlib.Path(folder)
