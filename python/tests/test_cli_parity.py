"""pg, simulate, learn, q_values and report against independent
computations and against the command line's own output."""

import json
import subprocess

import numpy as np
import pytest

import bellman
from conftest import cli, optimal_values, random_model


class TestQValues:
    def test_q_values_are_the_backup_written_here(self):
        P, R = random_model(15, 3, seed=31, terminal=(14,))
        mdp = bellman.from_arrays(P, R, terminal=[14])
        solution = bellman.solve(mdp, "policy-iteration", gamma=0.9,
                                 q_values=True)
        V = np.asarray(solution.values)
        # Q = sum_s' P (R + gamma V) by numpy; the terminal row is 0.
        expected = np.einsum("ast,ast->sa", P, R) + \
            0.9 * np.einsum("ast,t->sa", P, V)
        expected[14] = 0.0
        np.testing.assert_allclose(solution.q_values, expected, atol=1e-12)
        standalone = bellman.q_values(mdp, V, gamma=0.9)
        np.testing.assert_array_equal(standalone.q, solution.q_values)
        # The gap is the best minus the second best, by sorting here.
        ordered = np.sort(expected, axis=1)
        np.testing.assert_allclose(solution.action_gaps,
                                   ordered[:, -1] - ordered[:, -2],
                                   atol=1e-12)
        # The greedy policy of V* is optimal: its Q is the maximum.
        np.testing.assert_allclose(expected.max(axis=1), np.where(
            np.arange(15) == 14, 0.0, V), atol=1e-9)

    def test_a_tie_has_gap_zero(self, two_state):
        P, R = two_state
        # From state 1 both actions stay put for nothing: a tie.
        result = bellman.q_values(bellman.from_arrays(P, R), [1.0, 0.0],
                                  gamma=0.5)
        assert result.action_gaps[1] == 0.0
        np.testing.assert_allclose(result.q, [[1.0, 0.5], [0.0, 0.0]])

    def test_matches_solve_q_values_on_the_command_line(self, tmp_path):
        out = tmp_path / "solve.json"
        subprocess.run([cli(), "solve", "--world", "frozenlake4x4",
                        "--q-values", "--format", "json", "--output",
                        str(out)], check=True)
        printed = json.loads(out.read_text())
        solution = bellman.solve(bellman.load(world="frozenlake4x4"),
                                 q_values=True)
        np.testing.assert_allclose(solution.q_values, printed["q_values"],
                                   rtol=0, atol=1e-12)
        np.testing.assert_allclose(solution.action_gaps,
                                   printed["action_gaps"], atol=1e-12)

    @pytest.mark.parametrize("call, pattern", [
        (lambda m: bellman.q_values(m, np.zeros(3)), r"one|entries|3"),
        (lambda m: bellman.q_values(m, np.full(16, np.nan)),
         r"values: state 0: nan is not finite"),
        (lambda m: bellman.q_values(m, np.zeros((4, 4))), r"1-dimensional"),
        (lambda m: bellman.q_values(m, np.zeros(16), gamma=2.0),
         r"gamma must be in \[0, 1\]"),
        (lambda m: bellman.q_values(m, ["a"] * 16), r"must hold real"),
        (lambda m: bellman.solve(m, "relative-value-iteration",
                                 q_values=True), r"q_values does not apply"),
        (lambda m: bellman.solve(m, q_values="yes"), r"q_values takes True"),
    ])
    def test_bad_input(self, call, pattern):
        with pytest.raises(ValueError, match=pattern):
            call(bellman.load(world="frozenlake4x4"))


class TestPolicyGradient:
    def test_training_climbs_towards_the_optimum_and_stays_below_it(self):
        lake = bellman.load(world="frozenlake4x4")
        result = bellman.pg(lake, horizon=30, iterations=300, episodes=20,
                            exact_every=50, seed=3)
        curve = result.learning_curve
        exact = curve["exact_objective"][~np.isnan(curve["exact_objective"])]
        # No policy beats the finite-horizon optimum (backward induction).
        assert result.exact_objective <= result.optimum + 1e-12
        assert np.all(exact <= result.optimum + 1e-12)
        assert exact[-1] > exact[0]
        # policy = softmax(theta), computed here.
        theta = np.asarray(result.theta)
        softmax = np.exp(theta - theta.max(axis=1, keepdims=True))
        softmax /= softmax.sum(axis=1, keepdims=True)
        np.testing.assert_allclose(result.policy, softmax, atol=1e-12)
        assert result.gap == pytest.approx(result.optimum -
                                           result.exact_objective)

    def test_the_optimum_is_backward_induction(self):
        P, R = random_model(6, 2, seed=5)
        mdp = bellman.from_arrays(P, R)
        result = bellman.pg(mdp, horizon=4, iterations=1, episodes=2)
        expected = np.einsum("ast,ast->sa", P, R)
        V = np.zeros(6)
        for _ in range(4):
            V = (expected + np.einsum("ast,t->sa", P, V)).max(axis=1)
        assert result.optimum == pytest.approx(V[0], abs=1e-12)

    @pytest.mark.parametrize("options", [
        {"estimator": "full-return"}, {"estimator": "reward-to-go"},
        {"baseline": "td"}, {"baseline": "none"}, {"ascent": "plain"},
        {"ascent": "per-visit"},
        {"baseline": "state-values", "state_baseline": np.zeros(16)},
    ])
    def test_every_option_of_the_command_matches_it(self, options, tmp_path):
        arguments = {"horizon": 10, "iterations": 20, "episodes": 5,
                     "seed": 7}
        arguments.update(options)
        lake = bellman.load(world="frozenlake4x4")
        result = bellman.pg(lake, **arguments)
        if "state_baseline" in options:
            return  # the command has no file for a state baseline
        command = [cli(), "pg", "--world", "frozenlake4x4", "--format",
                   "json", "--output", str(tmp_path / "pg.json")]
        for key, value in arguments.items():
            command += ["--" + key.replace("_", "-"), str(value)]
        subprocess.run(command, check=True)
        printed = json.loads((tmp_path / "pg.json").read_text())
        np.testing.assert_array_equal(np.ravel(result.theta),
                                      printed["theta"])
        assert result.exact_objective == printed["exact_objective"]

    @pytest.mark.parametrize("baseline", ["exact", "td", "none"])
    def test_check_is_the_commands_and_the_baseline_lowers_the_variance(
            self, baseline, tmp_path):
        lake = bellman.load(world="frozenlake4x4")
        check = bellman.pg_check(lake, horizon=20, episodes=300,
                                 baseline=baseline, seed=2)
        out = tmp_path / "check.json"
        subprocess.run([cli(), "pg", "--world", "frozenlake4x4", "--check",
                        "--check-episodes", "300", "--horizon", "20",
                        "--baseline", baseline, "--seed", "2", "--format",
                        "json", "--output", str(out)], check=True)
        printed = json.loads(out.read_text())
        np.testing.assert_array_equal(np.ravel(check.exact_gradient),
                                      printed["exact_gradient"])
        for row in printed["estimators"]:
            name = row["estimator"]
            np.testing.assert_array_equal(np.ravel(check.estimate(name)),
                                          row["estimate"])
            assert check.error_norm(name) == row["error_norm"]
            assert check.total_variance(name) == row["total_variance"]
        # The reward-to-go drops terms of zero mean from the full return
        # (eq. 5), so on the same episodes its variance is no larger, up to
        # sampling noise; the exact baseline lowers it further (eq. 10).
        assert check.total_variance("reward-to-go") <= \
            1.05 * check.total_variance("full-return")
        if baseline == "exact":
            assert check.total_variance("baseline") <= \
                check.total_variance("reward-to-go")

    @pytest.mark.parametrize("options, pattern", [
        ({"estimator": "magic"}, r"magic"),
        ({"ascent": "sideways"}, r"sideways"),
        ({"baseline": "state-values"}, r"needs state_baseline"),
        ({"state_baseline": np.zeros(16)}, r"applies only with"),
        ({"baseline": "state-values", "state_baseline": np.zeros(3)},
         r"one value for each of the 16"),
        ({"initial_theta": np.zeros((16, 3))}, r"\(S, A\) = \(16, 4\)"),
        ({"initial_theta": np.full((16, 4), np.inf)}, r"finite|inf"),
        ({"episodes": 1}, r"episodes"),
        ({"horizon": 0}, r"horizon"),
        ({"gamma": 0.0}, r"gamma"),
        ({"horizon": 2.5}, r"horizon takes an integer"),
        ({"seed": -1}, r"seed must be in"),
    ])
    def test_bad_options(self, options, pattern):
        arguments = {"horizon": 5, "iterations": 5, "episodes": 3}
        arguments.update(options)
        with pytest.raises(ValueError, match=pattern):
            bellman.pg(bellman.load(world="frozenlake4x4"), **arguments)


class TestSimulateAndLearn:
    def test_simulation_matches_the_command_and_brackets_the_exact_value(
            self, tmp_path):
        lake = bellman.load(world="frozenlake4x4")
        result = bellman.simulate(lake, episodes=2000, seed=4)
        assert result.return_lower <= result.exact_truncated_value <= \
            result.return_upper
        out = tmp_path / "simulate.json"
        subprocess.run([cli(), "simulate", "--world", "frozenlake4x4",
                        "--episodes", "2000", "--seed", "4", "--format",
                        "json", "--output", str(out)], check=True)
        printed = json.loads(out.read_text())
        assert result.mean_return == printed["return"]["mean"]
        assert result.success_rate == printed["success"]["rate"]
        assert result.exact_value == printed["return"]["exact"]

    def test_a_deterministic_chain_succeeds_always(self, two_state):
        P, R = two_state
        mdp = bellman.from_arrays(P, R, terminal=[1])
        result = bellman.simulate(mdp, [0, 0], gamma=0.5, episodes=10)
        # walk pays 1 and ends at once: every return is exactly 1.
        assert result.successes == 10
        assert result.mean_return == 1.0 and result.exact_value == 1.0

    def test_q_learning_on_a_small_model_approaches_q_star(self):
        P, R = random_model(5, 2, seed=2)
        mdp = bellman.from_arrays(P, R)
        result = bellman.learn(mdp, gamma=0.5, steps=200000, start="exploring",
                               curve_points=2, seed=1)
        # Q* from numpy value iteration, independent of the module.
        V = optimal_values(P, R, 0.5)
        q_star = np.einsum("ast,ast->sa", P, R) + \
            0.5 * np.einsum("ast,t->sa", P, V)
        np.testing.assert_allclose(result.optimal_q, q_star, atol=1e-9)
        # 2e5 steps over 10 pairs at gamma 0.5: within 0.1 of Q*
        # (observed error about 0.01; control_test.cc bounds the rate).
        assert np.max(np.abs(result.q - q_star)) < 0.1
        assert result.visits.sum() == 200000
        assert result.curve["step"][-1] == 200000

    @pytest.mark.parametrize("call, pattern", [
        (lambda m: bellman.simulate(m, episodes=1), r"episodes must be in"),
        (lambda m: bellman.simulate(m, np.zeros(3, dtype=int)),
         r"one action for each of the 16"),
        (lambda m: bellman.simulate(m, gamma=1.0), r"gamma=1 needs a policy"),
        (lambda m: bellman.simulate(m, confidence=1.5), r"confidence"),
        (lambda m: bellman.learn(m, method="td-lambda"), r"td-lambda"),
        (lambda m: bellman.learn(m, gamma=1.0), r"gamma"),
        (lambda m: bellman.learn(m, alpha=-1.0), r"learning rate must be a number > 0"),
        (lambda m: bellman.learn(m, steps=0), r"steps must be in"),
        (lambda m: bellman.learn(m, start="anywhere"), r"anywhere"),
        (lambda m: bellman.learn("lake"), r"expected a model"),
    ])
    def test_bad_input(self, call, pattern):
        with pytest.raises(ValueError, match=pattern):
            call(bellman.load(world="frozenlake4x4"))


class TestReport:
    def test_the_folder_is_the_commands_byte_for_byte(self, tmp_path):
        # A 3x3 lake keeps the study's LPs and TD runs to a fraction of
        # a second.
        lake = tmp_path / "lake.txt"
        lake.write_text("SFF\nFHF\nFFG\n")
        command_out = tmp_path / "command"
        subprocess.run([cli(), "report", "--map", str(lake),
                        "--pg-iterations", "20", "--pictures", "svg",
                        "--out", str(command_out), "--quiet"], check=True,
                       stdout=subprocess.DEVNULL)
        folder = bellman.report(bellman.load(map=str(lake)),
                                tmp_path / "python", name=str(lake),
                                pg_iterations=20, pictures="svg")
        assert folder == tmp_path / "python"
        names = sorted(p.name for p in command_out.iterdir())
        assert names == sorted(p.name for p in folder.iterdir())
        assert "results.json" in names
        for name in names:
            assert (folder / name).read_bytes() == \
                (command_out / name).read_bytes(), name

    @pytest.mark.parametrize("make, pattern", [
        (lambda d: d / "file", r"exists and is not a folder"),
        (lambda d: d / "other", r"holds something other than a Bellman"),
        (lambda d: d / "missing" / "report", r"no such folder"),
        (lambda d: ".", r"names no folder of its own"),
    ])
    def test_bad_folders_are_refused_before_any_work(self, make, pattern,
                                                     tmp_path):
        (tmp_path / "file").write_text("x")
        (tmp_path / "other").mkdir()
        (tmp_path / "other" / "notes.txt").write_text("keep")
        with pytest.raises(ValueError, match=pattern):
            bellman.report(bellman.load(world="frozenlake4x4"),
                           make(tmp_path), pg_iterations=1)
        assert (tmp_path / "other" / "notes.txt").read_text() == "keep"

    @pytest.mark.parametrize("options, pattern", [
        ({"gamma": 1.0}, r"gamma must be in \[0, 1\)"),
        ({"pictures": "gif"}, r"pictures must be png or svg"),
        ({"pg_iterations": 0}, r"pg_iterations must be in"),
        ({"out": 3}, r"out takes a name"),
    ])
    def test_bad_options(self, options, pattern, tmp_path):
        arguments = {"out": str(tmp_path / "r"), "pg_iterations": 1}
        arguments.update(options)
        with pytest.raises(ValueError, match=pattern):
            bellman.report(bellman.load(world="frozenlake4x4"), **arguments)
        assert not (tmp_path / "r").exists()
