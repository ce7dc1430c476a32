"""Planning: every planner of the C++ registry, by name."""

import numpy as np

from bellman import _arguments as arguments
from bellman import _bellman


def planners(criterion=None):
    """The planners' names, as ``solve``'s ``algorithm`` takes them; with
    ``criterion`` ("discounted", "finite-horizon", "average-reward") only
    those that optimise it."""
    return [name for name, optimises in _bellman._planners()
            if criterion is None or optimises == criterion]


def lp_backends():
    """The LP backends compiled in; the first is the default."""
    return _bellman._lp_backends()


def solve(mdp, algorithm="value-iteration", *, gamma=None, tolerance=None,
          epsilon=None, max_iterations=None, evaluation_sweeps=None,
          horizon=None, aperiodicity=None, threads=None, initial_policy=None,
          lp_backend=None, lp_method=None, lp_iteration_limit=None,
          lp_time_limit=None, tie_tolerance=None, q_values=False):
    """V* and an optimal policy of ``mdp`` by ``algorithm``.

    The options are ``bellman solve``'s, with their defaults (gamma 0.9,
    tolerance 1e-3 on the planner's stopping quantity, 1000 iterations, 20
    evaluation sweeps, every core); one a planner does not read raises
    ValueError rather than being ignored. ``finite-horizon`` needs
    ``horizon`` and fills ``stage_values`` and ``stage_policies``;
    ``relative-value-iteration`` (no gamma; ``aperiodicity`` is its tau)
    returns the bias as ``values`` and the optimal gain's certified interval
    [``gain_lower``, ``gain_upper``]. ``epsilon`` > 0 stops as soon as the certified bound
    ||V - V*|| <= epsilon holds. The GIL is released while the planner runs,
    and Ctrl-C stops it between iterations (KeyboardInterrupt).

    The lp planner takes ``lp_backend`` (one of ``lp_backends()``),
    ``lp_method`` ("automatic", "primal-simplex", "dual-simplex",
    "barrier"), ``lp_iteration_limit`` and ``lp_time_limit`` (seconds),
    as ``bellman solve``'s ``--lp-*`` options. ``q_values=True`` (the
    discounted planners, as ``solve --q-values``) also fills
    ``solution.q_values``, Q(s, a) of the returned values as an (S, A)
    view, and ``solution.action_gaps``, the best Q minus the second best
    (0 on a tie within ``tie_tolerance``, default 1e-9, the rule by which
    the greedy policy breaks ties).
    """
    if initial_policy is not None:
        initial_policy = _integers(initial_policy, "initial_policy")
    a = arguments
    return _bellman._solve(
        a.model(mdp), a.text(algorithm, "algorithm"), a.optional(a.real, gamma, "gamma"),
        a.optional(a.real, tolerance, "tolerance"),
        a.optional(a.real, epsilon, "epsilon"),
        a.optional(a.bounded_integer, max_iterations, "max_iterations"),
        a.optional(a.bounded_integer, evaluation_sweeps, "evaluation_sweeps"),
        a.optional(a.bounded_integer, horizon, "horizon"),
        a.optional(a.real, aperiodicity, "aperiodicity"),
        a.optional(a.bounded_integer, threads, "threads"), initial_policy,
        a.optional(a.text, lp_backend, "lp_backend"),
        a.optional(a.text, lp_method, "lp_method"),
        a.optional(a.bounded_integer, lp_iteration_limit,
                   "lp_iteration_limit"),
        a.optional(a.real, lp_time_limit, "lp_time_limit"),
        a.optional(a.real, tie_tolerance, "tie_tolerance"),
        a.flag(q_values, "q_values"))


def q_values(mdp, values, *, gamma=0.9, tie_tolerance=1e-9):
    """Q(s, a) = r(s, a) + gamma sum_s' P(s'|s,a) V(s') of any ``values``
    (one per state), with each state's action gap, as ``solve --q-values``
    prints them: an object with ``q`` (S, A) and ``action_gaps`` (S,),
    read-only views of memory it owns."""
    return _bellman._q_values(arguments.model(mdp), arguments.real_array(values, "values"),
                              arguments.real(gamma, "gamma"),
                              arguments.real(tie_tolerance, "tie_tolerance"))


def _integers(values, name):
    """``values`` as a list of Python ints; anything not an integer (a
    float, a bool, a string) raises ValueError naming ``name``."""
    array = np.asarray(values)
    if array.ndim != 1 or not (np.issubdtype(array.dtype, np.integer)
                               or array.size == 0):
        raise ValueError(f"{name} must be a 1-D sequence of integer actions, "
                         f"got {array.dtype} of shape {array.shape}")
    return [arguments.bounded_integer(a, name) for a in array]
