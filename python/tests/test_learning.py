"""evaluate() and irl() against computations written here with numpy."""

import json
import subprocess

import numpy as np
import pytest

import bellman
from conftest import cli, random_model


def exact_value(P, R, policy_probabilities, gamma, terminal=()):
    """V^pi from (I - gamma P_pi) V = r_pi by numpy's dense solve; terminal
    states' rows are zero, so their value is 0."""
    A, S, _ = P.shape
    expected = np.einsum("ast,ast->sa", P, R)
    P_pi = np.einsum("sa,ast->st", policy_probabilities, P)
    r_pi = np.einsum("sa,sa->s", policy_probabilities, expected)
    for s in terminal:
        P_pi[s] = 0.0
        r_pi[s] = 0.0
    return np.linalg.solve(np.eye(S) - gamma * P_pi, r_pi)


class TestEvaluate:
    def test_exact_evaluation_of_deterministic_and_stochastic_policies(self):
        P, R = random_model(20, 3, seed=21, terminal=(19,))
        mdp = bellman.from_arrays(P, R, terminal=[19])
        rng = np.random.default_rng(5)
        actions = rng.integers(0, 3, size=20)
        probabilities = rng.random((20, 3))
        probabilities /= probabilities.sum(axis=1, keepdims=True)
        for given, pi in ((actions, np.eye(3)[actions]),
                          (probabilities, probabilities)):
            result = bellman.evaluate(mdp, given, gamma=0.95)
            np.testing.assert_allclose(
                result.values, exact_value(P, R, pi, 0.95, terminal=(19,)),
                atol=1e-9)

    def test_lstd_on_expected_transitions_is_exact_with_tabular_features(self):
        # Tabular features can represent V^pi, and the expected transitions
        # leave no sampling error: LSTD's fixed point is V^pi itself.
        P, R = random_model(12, 2, seed=8)
        mdp = bellman.from_arrays(P, R)
        policy = np.zeros(12, dtype=int)
        result = bellman.evaluate(mdp, policy, "lstd", features="tabular",
                                  expected=True, gamma=0.9)
        np.testing.assert_allclose(
            result.values, exact_value(P, R, np.eye(2)[policy], 0.9),
            atol=1e-8)

    @pytest.mark.parametrize("method, options, flags", [
        ("td", {"nu": "on-policy", "horizon": 30, "batch": 2,
                "step_size": 0.3, "step_schedule": "constant"},
         ["--features", "tabular"]),
        ("td", {"nu": "replay", "buffer_size": 500, "step_decay": 50.0},
         ["--features", "tabular"]),
        ("fitted-td", {"loss": "huber", "loss_scale": 0.5,
                       "tolerance": 1e-6, "max_outer_iterations": 20},
         ["--features", "poly:2"]),
        ("lstd", {"ridge": 1e-3}, ["--features", "poly:2"]),
    ])
    def test_the_commands_options_give_the_commands_values(
            self, method, options, flags, tmp_path):
        lake = bellman.load(world="frozenlake4x4")
        uniform = np.full((16, 4), 0.25)
        features = flags[1]
        result = bellman.evaluate(lake, uniform, method, features=features,
                                  samples=2000, seed=5, **options)
        out = tmp_path / "evaluate.json"
        command = [cli(), "evaluate", "--world", "frozenlake4x4", "--method",
                   method, "--policy-kind", "uniform", "--samples", "2000",
                   "--seed", "5", "--format", "json", "--output", str(out)]
        command += flags
        for key, value in options.items():
            command += ["--" + key.replace("_", "-"), str(value)]
        # Exit 3: fitted TD stopped at its iteration limit, as here.
        assert subprocess.run(command).returncode in (0, 3)
        printed = json.loads(out.read_text())
        np.testing.assert_allclose(result.values, printed["values"],
                                   rtol=0, atol=1e-12)

    @pytest.mark.parametrize("arguments, pattern", [
        ({"method": "exact", "ridge": 0.1}, r"ridge applies only with "
                                            r"method lstd"),
        ({"method": "td", "features": "tabular", "loss": "huber"},
         r"loss applies only with method fitted-td"),
        ({"method": "td", "features": "tabular", "horizon": 5},
         r"horizon applies only where samples come from episodes"),
        ({"method": "td", "features": "tabular", "nu": "replay",
          "step_schedule": "constant", "step_decay": 3.0},
         r"step_decay applies only with method td and step_schedule"),
        ({"method": "lstd", "features": "tabular", "expected": True,
          "nu": "uniform"}, r"nu applies only where samples are drawn"),
        ({"method": "td", "features": "tabular", "nu": "sideways"},
         r"sideways"),
        ({"method": "td", "features": "tabular", "batch": 1.5},
         r"batch takes an integer"),
        ({"method": "td", "colour": "red"}, r"evaluate takes no option colour"),
        ({"method": "exact", "seed": 3}, r"seed does not apply"),
        ({"policy": np.zeros(5, dtype=int)}, r"one action for each of the 12"),
        ({"policy": np.full(12, 2)}, r"policy: state 0: action 2 out of range"),
        ({"policy": np.full((12, 2), 0.7)}, r"state 0"),
        ({"policy": np.zeros(12), "method": "exact"}, r"got dtype float64"),
        ({"method": "exact", "features": "poly:2"}, r"features do not apply"),
        ({"method": "exact", "samples": 10}, r"samples does not apply"),
        ({"method": "guesswork"}, r"unknown"),
    ])
    def test_bad_arguments(self, arguments, pattern):
        P, R = random_model(12, 2, seed=8)
        mdp = bellman.from_arrays(P, R)
        arguments.setdefault("policy", np.zeros(12, dtype=int))
        with pytest.raises(ValueError, match=pattern):
            bellman.evaluate(mdp, **arguments)


def lake_arrays(mdp):
    """P[a][s][s'] of a model with terminal states absorbing (IRL's model,
    docs/irl.md), from the model's CSR views."""
    S, A = mdp.num_states, mdp.num_actions
    P = np.zeros((A, S, S))
    offsets = mdp.row_offsets
    for row in range(A * S):
        a, s = divmod(row, S)
        if mdp.terminal_flags[s]:
            P[a, s, s] = 1.0
        for k in range(offsets[row], offsets[row + 1]):
            P[a, s, mdp.next_states[k]] += mdp.probabilities[k]
    return P


class TestIrl:
    @pytest.mark.parametrize("backend", bellman.lp_backends())
    def test_the_optimal_policy_is_optimal_under_the_recovered_reward(
            self, backend):
        lake = bellman.load(world="frozenlake4x4")
        expert = np.asarray(bellman.solve(lake, "policy-iteration").policy)
        result = bellman.irl(lake, expert, gamma=0.9, l1=0.5,
                             lp_backend=backend)
        assert result.solved and result.expert_optimal, result.summary.message
        # Ng & Russell's condition, computed here: under R received in every
        # state, (P_pi(s) - P_a(s)) (I - gamma P_pi)^-1 R >= 0.
        P = lake_arrays(lake)
        S = lake.num_states
        P_pi = P[expert, np.arange(S)]
        V = np.linalg.solve(np.eye(S) - 0.9 * P_pi, result.reward)
        for a in range(4):
            advantage = (P_pi - P[a]) @ V
            assert advantage.min() >= -1e-8
        assert np.max(np.abs(result.reward)) <= 1.0 + 1e-9

    def test_the_path_objective_falls_and_the_threshold_zeroes_the_reward(
            self):
        lake = bellman.load(world="frozenlake4x4")
        expert = np.asarray(bellman.solve(lake, "policy-iteration").policy)
        l1_values, results = bellman.irl_path(lake, expert, points=5)
        objectives = [result.objective for result in results]
        # The feasible set does not depend on l1 and the penalty grows with
        # it, so the optimum cannot rise.
        assert all(b <= a + 1e-9 for a, b in zip(objectives, objectives[1:]))
        assert l1_values[0] == 0.0
        threshold = bellman.irl_threshold(lake, expert)
        assert l1_values[-1] == threshold
        above = bellman.irl(lake, expert, l1=1.01 * threshold)
        below = bellman.irl(lake, expert, l1=0.9 * threshold)
        assert above.reward_l1_norm <= 1e-7
        assert below.reward_l1_norm > 1e-3

    def test_the_lp_options_reach_every_lp_of_the_path(self):
        lake = bellman.load(world="frozenlake4x4")
        expert = np.asarray(bellman.solve(lake, "policy-iteration").policy)
        backend = bellman.lp_backends()[0]
        plain = bellman.irl_path(lake, expert, points=3, lp_backend=backend)
        dual = bellman.irl_path(lake, expert, points=3, lp_backend=backend,
                                lp_method="dual-simplex")
        # The optimum does not depend on the simplex that finds it.
        np.testing.assert_allclose(plain[0], dual[0], rtol=1e-7)
        for a, b in zip(plain[1], dual[1]):
            assert a.objective == pytest.approx(b.objective, abs=1e-7)
        # No iterations allowed: the LP stops at its limit, unsolved.
        stopped = bellman.irl(lake, expert, lp_iteration_limit=0)
        assert not stopped.solved
        with pytest.raises(ValueError, match=r"lp_time_limit must be >= 0"):
            bellman.irl(lake, expert, lp_time_limit=-1.0)
        with pytest.raises(ValueError, match=r"LP method"):
            bellman.irl(lake, expert, lp_method="guess")

    def test_a_policy_out_of_range(self):
        with pytest.raises(ValueError, match=r"action 9 out of range"):
            bellman.irl(bellman.load(world="frozenlake4x4"), np.full(16, 9))
