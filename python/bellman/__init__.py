"""Bellman: finite Markov decision processes, planned, evaluated and inverted.

Models come from numpy and scipy arrays (``from_arrays``), a transitions table
(``from_transitions``), a Gymnasium environment or its ``P`` table
(``from_gym``), and every source of the command line: built-in worlds, lake
maps, random lakes and model files (``load``). ``solve`` runs any planner of
``planners()``; ``evaluate`` any method of ``evaluation_methods()``; ``irl``,
``irl_path`` and ``irl_threshold`` invert a policy by Ng & Russell's LP;
``q_values`` gives Q and the action gaps; ``pg`` trains a softmax policy by
policy gradient; ``simulate`` runs Monte-Carlo episodes against the exact
values; ``learn`` runs Q-learning, SARSA or expected SARSA; ``report``
writes the course study's folder. Arrays coming back are read-only numpy
views of memory the returned object owns.

    import bellman
    lake = bellman.load(world="frozenlake8x8")
    solution = bellman.solve(lake, "policy-iteration", gamma=0.9)
    solution.values, solution.policy, solution.summary.value_error_bound

``bellman.mdptoolbox`` is a drop-in for pymdptoolbox.
"""

from bellman._bellman import (
    ControlResult,
    EstimatorCheck,
    EvaluationResult,
    IrlResult,
    LpResult,
    Mdp,
    PolicyGradientResult,
    QValues,
    SimulationResult,
    Solution,
    Summary,
)
from bellman._learning import (
    control_methods,
    evaluate,
    evaluation_methods,
    irl,
    irl_path,
    irl_threshold,
    learn,
    pg,
    pg_check,
    pg_names,
    report,
    simulate,
)
from bellman._models import (
    from_arrays,
    from_gym,
    from_transitions,
    load,
    read_model,
    transition_matrices,
    worlds,
)
from bellman._planning import lp_backends, planners, q_values, solve

__all__ = [
    "ControlResult",
    "EstimatorCheck",
    "EvaluationResult",
    "IrlResult",
    "LpResult",
    "Mdp",
    "PolicyGradientResult",
    "QValues",
    "SimulationResult",
    "Solution",
    "Summary",
    "control_methods",
    "evaluate",
    "evaluation_methods",
    "from_arrays",
    "from_gym",
    "from_transitions",
    "irl",
    "irl_path",
    "irl_threshold",
    "learn",
    "load",
    "lp_backends",
    "pg",
    "pg_check",
    "pg_names",
    "planners",
    "q_values",
    "read_model",
    "report",
    "simulate",
    "solve",
    "transition_matrices",
    "worlds",
]
