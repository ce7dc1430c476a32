"""Models from arrays, tables, Gymnasium and the command line's sources."""

import math

import numpy as np
import pytest
import scipy.sparse

import bellman
from conftest import random_model


def dense_arrays(mdp):
    """P[a][s][s'] and r(s,a) rebuilt from the model's CSR views."""
    S, A = mdp.num_states, mdp.num_actions
    P = np.zeros((A, S, S))
    offsets = mdp.row_offsets
    for row in range(A * S):
        a, s = divmod(row, S)
        for k in range(offsets[row], offsets[row + 1]):
            P[a, s, mdp.next_states[k]] += mdp.probabilities[k]
    expected = np.asarray(mdp.expected_rewards).reshape(A, S).T
    return P, expected


class TestFromArrays:
    def test_dense_model_keeps_probabilities_and_expected_rewards(self):
        P, R = random_model(12, 3, seed=4)
        mdp = bellman.from_arrays(P, R)
        assert (mdp.num_states, mdp.num_actions) == (12, 3)
        rebuilt, expected = dense_arrays(mdp)
        np.testing.assert_allclose(rebuilt, P, atol=1e-15)
        # r(s,a) = sum_s' P(s'|s,a) r(s,a,s'), computed here by numpy.
        np.testing.assert_allclose(expected, np.einsum("ast,ast->sa", P, R),
                                   atol=1e-14)

    @pytest.mark.parametrize("form", ["SA", "S", "ASS", "sparse"])
    def test_every_reward_form_gives_the_same_expected_rewards(self, form):
        P, R3 = random_model(9, 2, seed=7)
        expected = np.einsum("ast,ast->sa", P, R3)
        if form == "SA":
            R, want = expected, expected
        elif form == "S":
            R = expected[:, 0]
            want = np.repeat(R[:, None], 2, axis=1)
        elif form == "ASS":
            R, want = R3, expected
        else:
            R = [scipy.sparse.csr_matrix(R3[a] * (P[a] > 0)) for a in range(2)]
            want = expected
        _, got = dense_arrays(bellman.from_arrays(P, R))
        np.testing.assert_allclose(got, want, atol=1e-14)

    def test_sparse_transitions_give_the_same_model_as_dense(self):
        P, R = random_model(15, 4, seed=2)
        dense = bellman.from_arrays(P, R)
        for kind in (scipy.sparse.csr_matrix, scipy.sparse.csc_matrix,
                     scipy.sparse.coo_matrix):
            sparse = bellman.from_arrays([kind(P[a]) for a in range(4)], R)
            for field in ("row_offsets", "next_states", "probabilities",
                          "rewards", "expected_rewards"):
                np.testing.assert_array_equal(getattr(sparse, field),
                                              getattr(dense, field))

    def test_terminal_states_take_value_zero_and_drop_their_self_loops(self):
        P, R = random_model(6, 2, seed=3, terminal=(5,))
        mdp = bellman.from_arrays(P, R, terminal=[5])
        assert list(mdp.terminal_flags) == [0, 0, 0, 0, 0, 1]
        offsets = mdp.row_offsets
        for a in range(2):
            assert offsets[a * 6 + 5] == offsets[a * 6 + 6]  # empty row

    def test_start_and_names_travel_with_the_model(self):
        P, R = random_model(3, 2, seed=1)
        mdp = bellman.from_arrays(P, R, start=[0.5, 0.5, 0],
                                  state_names=["a", "b", "c"],
                                  action_names=["go", "stay"])
        np.testing.assert_array_equal(mdp.start, [0.5, 0.5, 0.0])
        assert mdp.state_names == ["a", "b", "c"]
        assert mdp.action_names == ["go", "stay"]

    def test_views_are_read_only_and_outlive_the_name(self):
        P, R = random_model(5, 2, seed=5)
        probabilities = bellman.from_arrays(P, R).probabilities
        with pytest.raises(ValueError):
            probabilities[0] = 2.0
        # The view keeps its model alive after the last name of it is gone.
        assert math.isclose(probabilities.sum(), 10.0)

    def test_transition_matrices_round_trip(self):
        P, R = random_model(8, 3, seed=9)
        matrices = bellman.transition_matrices(bellman.from_arrays(P, R))
        for a in range(3):
            np.testing.assert_allclose(matrices[a].toarray(), P[a],
                                       atol=1e-15)


class TestBadArrays:
    def test_a_row_that_does_not_sum_to_one_names_state_action_and_sum(self):
        P, R = random_model(4, 2, seed=1)
        P[1, 2] *= 0.9
        with pytest.raises(ValueError,
                           match=r"^P: state 2, action 1: probabilities sum "
                                 r"to 0\.9"):
            bellman.from_arrays(P, R)

    def test_negative_probability(self):
        P, R = random_model(4, 2, seed=1)
        P[0, 3, :] = [0.5, 0.7, -0.2, 0.0]
        with pytest.raises(ValueError, match=r"state 3, action 0, next state "
                                             r"2: probability -0\.2"):
            bellman.from_arrays(P, R)

    @pytest.mark.parametrize("where", ["P", "R"])
    def test_nan_names_its_place(self, where):
        P, R = random_model(4, 2, seed=1)
        if where == "P":
            P[1, 0, 0] = math.nan
            pattern = r"state 0, action 1, next state 0: probability nan"
        else:
            R[0, 2, :] = math.nan
            pattern = r"state 2, action 0, next state \d: reward nan"
        with pytest.raises(ValueError, match=pattern):
            bellman.from_arrays(P, R)

    @pytest.mark.parametrize("P, pattern", [
        (np.ones((2, 3)), r"P must have shape \(A, S, S\), got \(2, 3\)"),
        (np.ones((2, 3, 4)), r"P must have shape \(A, S, S\)"),
        (np.array([[["a"]]]), r"P must hold real numbers, got dtype <U1"),
        (np.ones((1, 2, 2), dtype=complex), r"got dtype complex128"),
        ([[[1.0]], [[1.0, 0.0]]], r"P\[1\] must be square"),
        ([], r"P has no actions"),
    ])
    def test_wrong_shapes_and_dtypes(self, P, pattern):
        with pytest.raises(ValueError, match=pattern):
            bellman.from_arrays(P, np.zeros(1))

    def test_wrong_reward_shape_lists_the_accepted_ones(self):
        P, _ = random_model(3, 2, seed=1)
        with pytest.raises(ValueError, match=r"R must have shape \(S, A\) = "
                                             r"\(3, 2\), \(S,\) = \(3,\) or"):
            bellman.from_arrays(P, np.zeros((2, 3)))

    def test_terminal_state_that_moves(self):
        P, R = random_model(3, 1, seed=1)
        with pytest.raises(ValueError, match=r"state 0 is terminal but action "
                                             r"0 leads to state"):
            bellman.from_arrays(P, R, terminal=[0])

    def test_malformed_index_pointer_is_refused_before_it_is_read(self):
        # scipy refuses most malformed matrices itself; the extension checks
        # again, since a decreasing indptr would read outside the arrays.
        from bellman import _bellman
        for indptr, pattern in (([0, 2, 1, 3], r"indptr decreases at state 1"),
                                ([1, 1, 2, 3], r"indptr must run from 0"),
                                ([0, 1, 2], r"indptr has 3 entries, not S \+ "
                                            r"1 = 4")):
            rows = _bellman._ActionRows(np.array(indptr), np.array([0, 1, 2]),
                                        np.ones(3), np.zeros(3))
            with pytest.raises(ValueError, match=r"^P\[0\]: " + pattern):
                _bellman._build_from_rows(3, [rows], [], None, [], [], 1e-9,
                                          "P")


class TestTablesAndGym:
    def test_transitions_table_is_the_json_format(self):
        mdp = bellman.from_transitions(
            3, 2, [(0, 0, 1, 0.5, 0), (0, 0, 2, 0.5, 1), (1, 0, 2, 1, 1),
                   (0, 1, 0, 1, 0), (1, 1, 0, 1, 0)], terminal=[2],
            start=[0, 1, 0])
        P, expected = dense_arrays(mdp)
        assert P[0, 0, 1] == 0.5 and P[0, 0, 2] == 0.5
        np.testing.assert_allclose(expected[:, 0], [0.5, 1.0, 0.0])

    def test_transitions_with_a_fractional_index(self):
        with pytest.raises(ValueError, match=r"transitions\[1\]: action 0\.5"):
            bellman.from_transitions(2, 1, [(0, 0, 1, 1, 0), (1, 0.5, 1, 1, 0)])

    def gym_lake(self):
        """Gymnasium's FrozenLake 2x2 'SF/HG' table written out by hand, not
        slippery: numpy integer keys, as env.unwrapped.P has after some
        wrappers."""
        moves = {0: (0, -1), 1: (1, 0), 2: (0, 1), 3: (-1, 0)}
        cells = "SFHG"
        table = {}
        for s in range(4):
            row, col = divmod(s, 2)
            actions = {}
            for a, (dr, dc) in moves.items():
                if cells[s] in "HG":
                    actions[np.int64(a)] = [(1.0, s, 0.0, True)]
                    continue
                r2 = min(max(row + dr, 0), 1)
                c2 = min(max(col + dc, 0), 1)
                s2 = r2 * 2 + c2
                actions[np.int64(a)] = [(1.0, np.int64(s2),
                                         float(cells[s2] == "G"),
                                         np.bool_(cells[s2] in "HG"))]
            table[np.int64(s)] = actions
        return table

    def test_gym_table_and_environment(self):
        table = self.gym_lake()

        class Environment:  # what gymnasium.make returns, as far as P goes
            class unwrapped:
                P = table

        for source in (table, Environment()):
            mdp = bellman.from_gym(source)
            assert mdp.num_states == 4
            assert list(mdp.terminal_flags) == [0, 0, 1, 1]
            solution = bellman.solve(mdp, gamma=0.9, tolerance=1e-12)
            # Down from F reaches G and pays 1; S is one step further (down
            # from S falls into H, which ends the episode for nothing).
            np.testing.assert_allclose(solution.values, [0.9, 1.0, 0, 0],
                                       atol=1e-12)

    def test_gym_next_state_out_of_range(self):
        table = self.gym_lake()
        table[np.int64(1)][np.int64(2)] = [(1.0, 7, 0.0, False)]
        with pytest.raises(ValueError,
                           match=r"P\[1\]\[2\]\[0\]: next state 7 out of range"):
            bellman.from_gym(table)

    def test_gym_nan_probability(self):
        table = self.gym_lake()
        table[0][0] = [(math.nan, 0, 0.0, False)]
        with pytest.raises(ValueError,
                           match=r"P\[0\]\[0\]\[0\]: probability nan"):
            bellman.from_gym(table)


class TestLoad:
    def test_default_is_the_course_lake(self):
        lake = bellman.load()
        assert (lake.num_states, lake.num_actions) == (64, 4)
        assert lake.action_names == ["left", "down", "right", "up"]

    def test_world_options_and_random_lakes(self):
        slippery = bellman.load(world="frozenlake4x4",
                                success_probability=1 / 3)
        P, _ = dense_arrays(slippery)
        assert math.isclose(P[2, 0, 1], 1 / 3)  # right from S
        random_lake = bellman.load(random_size=6, hole_probability=0.1,
                                   map_seed=3)
        assert random_lake.num_states == 36

    @pytest.mark.parametrize("options, pattern", [
        ({"world": "nowhere"}, r"unknown world 'nowhere'; available: "),
        ({"world": "frozenlake4x4", "hole_probability": 0.1},
         r"takes no option hole_probability"),
        ({"random_size": 4, "world": "frozenlake4x4"},
         r"choose one model source"),
        ({"random_size": "four"}, r"random_size takes an integer value, got .four."),
        ({"success_probability": 2.0}, r"success probability must be in \[0, 1\], got 2"),
        ({"mdp": "/nonexistent/model.json"}, r"/nonexistent/model.json"),
    ])
    def test_bad_sources(self, options, pattern):
        with pytest.raises(ValueError, match=pattern):
            bellman.load(**options)


class TestModelFiles:
    CASSANDRA = """discount: 0.5
values: reward
states: 2
actions: 1
{observations}T: 0 : 0 : 1 1.0
T: 0 : 1 : 1 1.0
R: 0 : 0 : * : * 1.0
{o}"""

    def test_a_cassandra_file_gives_its_discount(self, tmp_path):
        path = tmp_path / "two.mdp"
        path.write_text(self.CASSANDRA.format(observations="", o=""))
        mdp, discount = bellman.read_model(mdp=str(path))
        assert discount == 0.5
        # State 1 stays put for nothing: terminal; state 0 pays 1 and moves.
        assert list(mdp.terminal_flags) == [0, 1]
        solution = bellman.solve(mdp, gamma=discount, tolerance=1e-12)
        np.testing.assert_allclose(solution.values, [1.0, 0.0], atol=1e-12)

    def test_a_pomdp_file_warns_that_observations_are_ignored(self, tmp_path):
        path = tmp_path / "two.POMDP"
        path.write_text(self.CASSANDRA.format(observations="observations: 2\n",
                                              o="O: * uniform\n"))
        with pytest.warns(UserWarning, match="observation"):
            mdp = bellman.load(mdp=path)
        assert mdp.num_states == 2

    def test_a_json_file_declares_no_discount(self, tmp_path):
        path = tmp_path / "chain.json"
        path.write_text('{"states": 2, "actions": 1, "transitions": '
                        '[[0, 0, 1, 1.0, 2.0]], "terminal": [1]}')
        mdp, discount = bellman.read_model(mdp=str(path))
        assert discount is None
        assert mdp.num_states == 2


class TestHostileInput:
    """Every entry point's bad input is a ValueError naming the place."""

    P = np.array([[[0.5, 0.5], [0.0, 1.0]]])
    R = np.zeros((2, 1))

    @pytest.mark.parametrize("call, pattern", [
        (lambda P, R: bellman.from_arrays(np.where(P == 1, np.inf, P), R),
         r"state 1, action 0, next state 1: probability inf"),
        (lambda P, R: bellman.from_arrays(P, np.full((2, 1), -np.inf)),
         r"reward -inf is not finite"),
        (lambda P, R: bellman.from_arrays(P, R, terminal=[2]),
         r"terminal state 2 out of range \[0, 2\)"),
        (lambda P, R: bellman.from_arrays(P, R, terminal=[2**70]),
         r"terminal state \d+ out of range"),
        (lambda P, R: bellman.from_arrays(P, R, terminal=[0.5]),
         r"terminal states must be integers"),
        (lambda P, R: bellman.from_arrays(P, R, start=[1.0]),
         r"start distribution has 1 entries, not S = 2"),
        (lambda P, R: bellman.from_arrays(P, R, start=[np.nan, 1.0]),
         r"start probability of state 0 is nan"),
        (lambda P, R: bellman.from_arrays(
            [scipy.sparse.csr_matrix(np.eye(2)).astype(complex)], R),
         r"P\[0\] must hold real numbers, got dtype complex128"),
        (lambda P, R: bellman.from_arrays(P, R, row_sum_tolerance="x"),
         r"row_sum_tolerance takes a real number"),
        (lambda P, R: bellman.from_transitions("2", 1, [(0, 0, 1, 1, 0)]),
         r"num_states takes an integer, got '2'"),
        (lambda P, R: bellman.from_transitions(2, 1, [(0, 0, np.nan, 1, 0)]),
         r"transitions\[0\]: next state nan is not an integer"),
        (lambda P, R: bellman.from_gym({0: {0: [("1", 0, 0.0, False)]}}),
         r"P\[0\]\[0\]\[0\]: probability must be a number"),
        (lambda P, R: bellman.from_gym({"a": {0: [(1.0, 0, 0.0, False)]}}),
         r"state key \"a\" is not an index"),
        (lambda P, R: bellman.from_gym({0.5: {0: [(1.0, 0, 0.0, False)]}}),
         r"state key \"0.5\" is not an index"),
        (lambda P, R: bellman.from_gym({0: {0: [(1.0, -1, 0.0, False)]}}),
         r"P\[0\]\[0\]\[0\]: next state -1 out of range"),
        (lambda P, R: bellman.from_gym({0: {0: [5]}}),
         r"P\[0\]\[0\]\[0\] must be \(p, s', r, terminated\)"),
        (lambda P, R: bellman.from_gym({0: {0: 5}}),
         r"P\[0\]\[0\] must be a list of outcomes"),
        (lambda P, R: bellman.from_gym({1: {0: [(1.0, 1, 0.0, False)]}}),
         r"state key \"1\" out of range"),
        (lambda P, R: bellman.from_gym({0: {0: [(1.0, 0, 0.0, 2)]}}),
         r"P\[0\]\[0\]\[0\]: terminated must be True or False, got 2"),
        (lambda P, R: bellman.solve(bellman.load(), epsilon=1e-6,
                                    tolerance=1e-3),
         r"tolerance does not apply with epsilon"),
        (lambda P, R: bellman.solve(bellman.load(), "value-iteration",
                                    initial_policy=[0] * 64),
         r"initial_policy does not apply to algorithm 'value-iteration'; it "
         r"applies to policy-iteration or inexact-policy-iteration"),
        (lambda P, R: bellman.solve(np.zeros(3)), r"expected a model"),
        (lambda P, R: bellman.solve(bellman.load(), gamma="x"),
         r"gamma takes a real number, got 'x'"),
        (lambda P, R: bellman.solve(bellman.load(), max_iterations=2**40),
         r"max_iterations must be in"),
        (lambda P, R: bellman.evaluate(bellman.load(), np.zeros(64, int),
                                       "td", seed="x"),
         r"seed takes an integer"),
        (lambda P, R: bellman.evaluate(bellman.load(), np.full(64, 2**62)),
         r"policy: state 0: action \d+ out of range"),
        (lambda P, R: bellman.simulate(bellman.load(),
                                       np.full((64, 4), np.nan)),
         r"state 0, action 0 has probability nan"),
    ])
    def test_value_error(self, call, pattern):
        with pytest.raises(ValueError, match=pattern):
            call(self.P, self.R)


class TestZeroCopy:
    """Every returned array is a read-only view of the result's memory."""

    @staticmethod
    def check_view(array, owner_type):
        assert not array.flags.writeable
        assert not array.flags.owndata
        base = array.base
        while isinstance(base, np.ndarray):
            base = base.base
        assert isinstance(base, owner_type), type(base)
        # The same memory each time it is asked for: a view, not a copy.
        return array.__array_interface__["data"][0]

    def test_every_result_array(self):
        lake = bellman.load(world="frozenlake4x4")
        solution = bellman.solve(lake, q_values=True)
        for name in ("values", "policy", "q_values", "action_gaps"):
            first = self.check_view(getattr(solution, name), bellman.Solution)
            assert first == getattr(solution, name).__array_interface__[
                "data"][0]
        self.check_view(solution.summary.change_history, bellman.Summary)
        stages = bellman.solve(lake, "finite-horizon", horizon=3)
        for stage in stages.stage_values + stages.stage_policies:
            self.check_view(stage, bellman.Solution)
        q = bellman.q_values(lake, solution.values)
        self.check_view(q.q, bellman.QValues)
        self.check_view(q.action_gaps, bellman.QValues)
        for name in ("row_offsets", "next_states", "probabilities",
                     "expected_rewards", "terminal_flags", "start"):
            self.check_view(getattr(lake, name), bellman.Mdp)
        # A lake keeps one reward per next state: its per-entry rewards are
        # made on request, the value of each entry's next state.
        cells = "SFFF" "FHFH" "FFFH" "HFFG"
        np.testing.assert_array_equal(lake.rewards, [
            {"H": -1.0, "G": 1.0}.get(cells[s], 0.0) for s in lake.next_states])
        pg = bellman.pg(lake, horizon=5, iterations=3, episodes=2)
        for name in ("theta", "policy", "learning_curve"):
            self.check_view(getattr(pg, name), bellman.PolicyGradientResult)
        learned = bellman.learn(lake, steps=1000, curve_points=1)
        for name in ("q", "visits", "optimal_q", "policy", "curve"):
            self.check_view(getattr(learned, name), bellman.ControlResult)
        evaluation = bellman.evaluate(lake, solution.policy)
        self.check_view(evaluation.values, bellman.EvaluationResult)
        irl = bellman.irl(lake, solution.policy)
        self.check_view(irl.reward, bellman.IrlResult)

    def test_sparse_matrices_share_the_models_arrays(self):
        lake = bellman.load(world="frozenlake4x4")
        for matrix in bellman.transition_matrices(lake):
            assert np.shares_memory(matrix.data, lake.probabilities)
            assert np.shares_memory(matrix.indices, lake.next_states)
