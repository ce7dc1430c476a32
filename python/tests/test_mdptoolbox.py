"""bellman.mdptoolbox's algorithms against pymdptoolbox's published numbers
(its docstrings' examples) and against the rules written out here in plain
numpy, sharing no code with the facade."""

import math
import os
import signal
import threading
import time

import numpy as np
import pytest
import scipy.sparse as sp

import bellman.mdptoolbox as mdptoolbox
from bellman.mdptoolbox import example, mdp


def random_dense(num_states, num_actions, seed):
    """P (A, S, S) with rows of 1 to 4 random states, R (S, A) in [-1, 1]."""
    rng = np.random.default_rng(seed)
    P = np.zeros((num_actions, num_states, num_states))
    for a in range(num_actions):
        for s in range(num_states):
            targets = rng.choice(num_states, size=rng.integers(1, 5),
                                 replace=False)
            weights = rng.random(len(targets)) + 0.1
            P[a, s, targets] = weights / weights.sum()
    return P, rng.uniform(-1, 1, size=(num_states, num_actions))


def backup(P, R_sa, V, gamma):
    """Q(s, a) = R(s, a) + gamma sum_s' P(s'|s,a) V(s'), as an (S, A) array."""
    return R_sa + gamma * np.einsum("ast,t->sa", P, V)


def reference_value_iteration(P, R_sa, gamma, epsilon=0.01):
    """pymdptoolbox's documented value iteration: stop when
    span(V_n - V_{n-1}) < epsilon (1 - gamma) / gamma or at Puterman's bound
    ceil(log(thresh / span(V_1 - V_0)) / log(gamma k)),
    k = 1 - sum_j min_{s,a} P(j|s,a). Returns V, policy, iterations, bound."""
    thresh = epsilon * (1 - gamma) / gamma
    k = 1 - P.min(axis=(0, 1)).sum()
    first = backup(P, R_sa, np.zeros(P.shape[1]), gamma).max(axis=1)
    bound = math.ceil(math.log(thresh / np.ptp(first)) / math.log(gamma * k))
    V = np.zeros(P.shape[1])
    for n in range(1, bound + 1):
        Q = backup(P, R_sa, V, gamma)
        V, previous = Q.max(axis=1), V
        if np.ptp(V - previous) < thresh:
            break
    return V, tuple(Q.argmax(axis=1)), n, bound


def test_value_iteration_matches_its_docstring_examples():
    P, R = example.forest()
    vi = mdp.ValueIteration(P, R, 0.96)
    assert vi.verbose is False
    vi.run()
    # pymdptoolbox prints them to 8 decimals.
    np.testing.assert_allclose(vi.V, (5.93215488, 9.38815488, 13.38815488),
                               atol=5e-9)
    assert vi.policy == (0, 0, 0) and vi.iter == 4
    P, R = example.small()
    for transitions in (P, [sp.csr_matrix(P[0]), sp.csr_matrix(P[1])]):
        vi = mdp.ValueIteration(transitions, R, 0.9)
        vi.run()
        np.testing.assert_allclose(vi.V, (40.048625392716815,
                                          33.65371175967546), rtol=1e-14)
        assert (vi.policy, vi.iter, vi.max_iter) == ((1, 0), 26, 28)
        assert isinstance(vi.V, tuple) and isinstance(vi.policy, tuple)
        assert vi.time >= 0


@pytest.mark.parametrize("seed", [1, 2, 3])
@pytest.mark.parametrize("gamma", [0.5, 0.9, 0.99])
def test_value_iteration_follows_the_documented_rule(seed, gamma):
    P, R = random_dense(25, 3, seed)
    V, policy, iterations, bound = reference_value_iteration(P, R, gamma)
    for transitions in (P, [sp.csr_matrix(m) for m in P]):
        vi = mdp.ValueIteration(transitions, R, gamma)
        assert vi.max_iter == bound
        vi.run()
        assert vi.iter == iterations and vi.policy == policy
        # Two codes summing in different orders: a few ulps per iteration.
        np.testing.assert_allclose(vi.V, V, rtol=1e-12, atol=1e-12)


def test_gauss_seidel_follows_the_documented_rule():
    P, R = random_dense(20, 3, seed=4)
    gamma, epsilon = 0.9, 0.01
    thresh = epsilon * (1 - gamma) / gamma
    _, _, _, bound = reference_value_iteration(P, R, gamma)
    V = np.zeros(20)
    for n in range(1, bound + 1):
        previous = V.copy()
        for s in range(20):  # in place, states in order
            V[s] = max(R[s, a] + gamma * P[a, s] @ V for a in range(3))
        if np.ptp(V - previous) < thresh:
            break
    policy = []
    for s in range(20):  # one more in-place pass picks the policy
        q = [R[s, a] + gamma * P[a, s] @ V for a in range(3)]
        V[s] = max(q)
        policy.append(int(np.argmax(q)))
    vigs = mdp.ValueIterationGS(P, R, gamma)
    assert vigs.max_iter == bound
    vigs.run()
    assert vigs.iter == n and vigs.policy == tuple(policy)
    np.testing.assert_allclose(vigs.V, V, rtol=1e-12, atol=1e-12)


def test_gauss_seidel_matches_its_docstring_example():
    P, R = example.forest()
    vigs = mdp.ValueIterationGS(P, R, 0.9)
    vigs.run()
    np.testing.assert_allclose(
        vigs.V, (25.5833879767579, 28.830654635546928, 32.83065463554693),
        rtol=1e-14)
    assert vigs.policy == (0, 0, 0)


@pytest.mark.parametrize("eval_type", [0, "matrix", 1, "iterative"])
def test_policy_iteration_is_the_policy_of_v_star(eval_type):
    P, R = random_dense(30, 4, seed=5)
    gamma = 0.9
    pi = mdp.PolicyIteration(P, R, gamma, eval_type=eval_type)
    # Starts from the greedy policy of the immediate rewards.
    assert tuple(pi.policy) == tuple(R.argmax(axis=1))
    pi.run()
    # The stopping policy is greedy in its own values, so its values solve
    # (I - gamma P_pi) V = R_pi, here solved by numpy.
    policy = np.array(pi.policy)
    P_pi = P[policy, np.arange(30)]
    exact = np.linalg.solve(np.eye(30) - gamma * P_pi,
                            R[np.arange(30), policy])
    tolerance = 1e-10 if pi.eval_type == "matrix" else 2e-4
    np.testing.assert_allclose(pi.V, exact, atol=tolerance)
    Q = backup(P, R, exact, gamma)
    assert tuple(Q.argmax(axis=1)) == pi.policy


def test_policy_iteration_matches_its_docstring_and_counts():
    P, R = example.forest()
    pi = mdp.PolicyIteration(P, R, 0.9)
    pi.run()
    np.testing.assert_allclose(pi.V, (26.244, 29.484, 33.484), rtol=1e-13)
    assert pi.policy == (0, 0, 0) and pi.iter == 2
    # max_iter stops with the last evaluated policy, not the improved one.
    P, R = random_dense(30, 4, seed=5)
    first = mdp.PolicyIteration(P, R, 0.9, max_iter=1)
    first.run()
    assert first.iter == 1
    assert first.policy == tuple(R.argmax(axis=1))


def test_policy_iteration_iterative_evaluation_rule():
    P, R = example.forest()
    pi = mdp.PolicyIteration(P, R, 0.9)
    # pymdptoolbox's sweeps from 0 until the sup-norm change is below
    # 1e-4 (1 - gamma) / gamma, written here.
    policy = np.asarray(pi.policy)
    P_pi, R_pi = P[policy, np.arange(3)], R[np.arange(3), policy]
    V = np.zeros(3)
    while True:
        V, previous = R_pi + 0.9 * P_pi @ V, V
        if np.abs(V - previous).max() < 1e-4 * 0.1 / 0.9:
            break
    pi._evalPolicyIterative()
    np.testing.assert_allclose(pi.V, V, rtol=1e-13)
    Ppolicy, Rpolicy = pi._computePpolicyPRpolicy()
    np.testing.assert_array_equal(Ppolicy, P_pi)
    np.testing.assert_array_equal(Rpolicy, R_pi)


def test_modified_policy_iteration_follows_the_documented_rule():
    P, R = random_dense(20, 3, seed=6)
    gamma, epsilon, sweeps = 0.9, 0.01, 10
    thresh = epsilon * (1 - gamma) / gamma
    V = np.full(20, R.min() / (1 - gamma))
    for n in range(1, 10000):
        Q = backup(P, R, V, gamma)
        policy, Vnext = Q.argmax(axis=1), Q.max(axis=1)
        variation, V = np.ptp(Vnext - V), Vnext
        if variation < thresh:
            break
        P_pi, R_pi = P[policy, np.arange(20)], R[np.arange(20), policy]
        for _ in range(sweeps):
            V, previous = R_pi + gamma * P_pi @ V, V
            if np.abs(V - previous).max() < thresh:
                break
    pim = mdp.PolicyIterationModified(P, R, gamma)
    pim.run()
    assert pim.iter == n and pim.policy == tuple(policy)
    np.testing.assert_allclose(pim.V, V, rtol=1e-12, atol=1e-12)


def test_modified_policy_iteration_matches_its_docstring_example():
    P, R = example.forest()
    pim = mdp.PolicyIterationModified(P, R, 0.9)
    pim.run()
    assert pim.policy == (0, 0, 0)
    np.testing.assert_allclose(
        pim.V, (21.81408652334702, 25.054086523347017, 29.054086523347017),
        rtol=1e-13)


def test_relative_value_iteration_matches_its_docstring_examples():
    P, R = example.forest()
    rvi = mdp.RelativeValueIteration(P, R)
    rvi.run()
    assert rvi.average_reward == pytest.approx(3.24, abs=1e-13)
    assert rvi.policy == (0, 0, 0) and rvi.iter == 4
    P, R = example.small()
    rvi = mdp.RelativeValueIteration(P, R)
    rvi.run()
    # The docstring's own check is one-sided (expected - V < 1e-12): V is
    # the iterate before the last backup, (10, 3.8934...), and the expected
    # values are the last backup's.
    assert all(e - v < 1e-12 for e, v in zip((10.0, 3.885235246411831),
                                             rvi.V))
    assert rvi.average_reward == pytest.approx(3.8852352464118312, abs=1e-13)
    assert rvi.policy == (1, 0) and rvi.iter == 29


def test_relative_value_iteration_follows_the_documented_rule():
    P, R = random_dense(15, 3, seed=7)
    V, gain = np.zeros(15), 0.0
    for n in range(1, 1001):
        Q = backup(P, R, V, 1.0)
        Vnext = Q.max(axis=1) - gain
        if np.ptp(Vnext - V) < 0.01:
            break
        V, gain = Vnext, Vnext[-1]
    rvi = mdp.RelativeValueIteration(P, R)
    rvi.run()
    assert rvi.iter == n and rvi.policy == tuple(Q.argmax(axis=1))
    assert rvi.average_reward == pytest.approx(gain + (Vnext - V).min(),
                                               abs=1e-12)
    np.testing.assert_allclose(rvi.V, V, atol=1e-12)


def test_finite_horizon_matches_its_docstring_example():
    P, R = example.forest()
    fh = mdp.FiniteHorizon(P, R, 0.9, 3)
    fh.run()
    np.testing.assert_allclose(fh.V, [[2.6973, 0.81, 0, 0],
                                      [5.9373, 3.24, 1, 0],
                                      [9.9373, 7.24, 4, 0]], atol=1e-12)
    np.testing.assert_array_equal(fh.policy, [[0, 0, 0], [0, 0, 1],
                                              [0, 0, 0]])
    assert not hasattr(fh, "iter")


def test_finite_horizon_terminal_reward_is_backward_induction():
    P, R = random_dense(10, 3, seed=8)
    h = np.linspace(-1, 1, 10)
    fh = mdp.FiniteHorizon(P, R, 0.8, 5, h=h)
    fh.run()
    V = h
    for stage in range(4, -1, -1):
        Q = backup(P, R, V, 0.8)
        V = Q.max(axis=1)
        np.testing.assert_allclose(fh.V[:, stage], V, rtol=1e-13, atol=1e-14)
        np.testing.assert_array_equal(fh.policy[:, stage], Q.argmax(axis=1))
    np.testing.assert_array_equal(fh.V[:, 5], h)


def test_lp_values_are_policy_iterations():
    P, R = random_dense(20, 3, seed=9)
    lp = mdp.LP(P, R, 0.9)
    lp.run()
    pi = mdp.PolicyIteration(P, R, 0.9)
    pi.run()
    # Two algorithms; the LP backend solves to about 1e-9.
    np.testing.assert_allclose(lp.V, pi.V, atol=1e-7)
    assert lp.policy == pi.policy
    assert mdp._LP is mdp.LP


def test_ties_go_to_the_first_maximal_action():
    # Actions 1 and 2 are the same and better than action 0 everywhere.
    P = np.array([np.eye(3), np.roll(np.eye(3), 1, axis=1),
                  np.roll(np.eye(3), 1, axis=1)])
    R = np.array([[0.0, 1.0, 1.0]] * 3)
    for algorithm in (mdp.ValueIteration, mdp.PolicyIteration,
                      mdp.PolicyIterationModified, mdp.ValueIterationGS):
        solver = algorithm(P, R, 0.9)
        solver.run()
        assert solver.policy == (1, 1, 1), algorithm.__name__
    rvi = mdp.RelativeValueIteration(P, R)
    rvi.run()
    assert rvi.policy == (1, 1, 1)


# np.matrix is one of the inputs pymdptoolbox takes, deprecated or not.
@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")
def test_reward_conventions_give_the_same_answer():
    P, R_sa = random_dense(12, 3, seed=10)
    # r(s,a,s') = R_sa(s,a) on every transition, dense and per-action sparse.
    R_ass = np.repeat(R_sa.T[:, :, None], 12, axis=2)
    results = []
    for transitions, reward in (
            (P, R_sa), (P, R_ass),
            (list(P), [sp.csr_matrix(m) for m in R_ass]),
            ({a: np.asmatrix(P[a]) for a in range(3)}, R_sa)):
        vi = mdp.ValueIteration(transitions, reward, 0.9)
        vi.run()
        results.append((vi.V, vi.policy, vi.iter))
    for V, policy, iterations in results[1:]:
        np.testing.assert_allclose(V, results[0][0], rtol=1e-13)
        assert (policy, iterations) == results[0][1:]
    # A reward of the state alone is shared by the actions.
    R_s = np.linspace(0, 1, 12)
    vi = mdp.ValueIteration(P, R_s, 0.9)
    assert all(r is vi.R[0] for r in vi.R)


def test_states_without_rewards_or_with_self_loops_are_plain_states():
    # Absorbing, reward-free states are ordinary states here.
    P = np.array([np.eye(4), np.eye(4)])
    P[1, 0] = [0, 1, 0, 0]
    vi = mdp.ValueIteration(P, np.zeros((4, 2)), 0.9)
    assert vi.max_iter == 1  # V = 0 is already the fixed point
    vi.run()
    assert vi.V == (0.0,) * 4 and vi.policy == (0,) * 4 and vi.iter == 1
    # A single state: the change is constant, of span 0, from the start.
    vi = mdp.ValueIteration(np.ones((2, 1, 1)), np.array([[1.0, 2.0]]), 0.5)
    vi.run()
    assert (vi.max_iter, vi.iter, vi.policy, vi.V) == (1, 1, (1,), (2.0,))
    # Every row the same distribution (k = 0): the second change is
    # constant, so two iterations end it.
    vi = mdp.ValueIteration(np.full((2, 2, 2), 0.5),
                            np.array([[1.0, 2.0], [0.0, 0.0]]), 0.5)
    assert vi.max_iter == 2
    vi.run()
    assert vi.iter == 2 and vi.policy == (1, 0)
    np.testing.assert_allclose(vi.V, (2.5, 0.5), rtol=1e-15)


def test_verbose_prints_a_row_per_iteration(capsys):
    P, R = example.small()
    vi = mdp.ValueIteration(P, R, 0.9)
    vi.setVerbose()
    vi.run()
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split() == ["Iteration", "Variation"]
    assert len(lines) == 1 + vi.iter + 1
    assert lines[-1] == "Iterating stopped, epsilon-optimal policy found."
    vi.setSilent()
    assert vi.verbose is False


def test_q_learning_shapes_and_checks():
    P, R = example.forest()
    np.random.seed(0)
    ql = mdp.QLearning(P, R, 0.96)
    ql.run()
    # The docstring's example, printed to 8 digits.
    np.testing.assert_allclose(ql.Q, [[11.198909, 10.34652034],
                                      [10.74229967, 11.74105792],
                                      [2.86980001, 12.25973286]], atol=1e-8)
    assert ql.policy == (0, 1, 1) and len(ql.V) == 3
    assert len(ql.mean_discrepancy) == 100
    with pytest.raises(AssertionError):
        mdp.QLearning(P, R, 0.96, n_iter=9999)
    with pytest.raises(mdptoolbox.error.StochasticError):
        mdp.QLearning(P * 0.5, R, 0.96)


def reference_q_learning(P, reward, gamma, steps):
    """pymdptoolbox's documented Q-learning with numpy's global generator:
    restart every 100 steps, greedy with probability 1 - 1/log(n + 2), the
    next state where the row's running sum reaches a uniform draw, step
    1/sqrt(n + 2)."""
    A, S, _ = P.shape
    Q = np.zeros((S, A))
    changes = []
    s = np.random.randint(0, S)
    for n in range(1, steps + 1):
        if n % 100 == 0:
            s = np.random.randint(0, S)
        if np.random.random() < 1 - 1 / math.log(n + 2):
            a = Q[s].argmax()
        else:
            a = np.random.randint(0, A)
        u, total, t = np.random.random(), 0.0, -1
        while total < u and t < S - 1:
            t += 1
            total += P[a, s, t]
        dq = (reward(s, a, t) + gamma * Q[t].max() - Q[s, a]) / math.sqrt(
            n + 2)
        Q[s, a] += dq
        changes.append(abs(dq))
        s = t
    # Only whole blocks of 100 steps count.
    return Q, [np.mean(changes[k:k + 100])
               for k in range(0, steps - steps % 100, 100)]


@pytest.mark.parametrize("convention", ["s", "sa", "ass", "sparse"])
def test_q_learning_is_pymdptoolbox_draw_for_draw(convention):
    # Probabilities that sum to 1 exactly (multiples of 1/8), so that the
    # model's rows are P's to the bit.
    rng = np.random.default_rng(12)
    P = rng.integers(0, 3, size=(3, 7, 7)).astype(float)
    P[:, :, 0] += 1
    P = np.floor(P / P.sum(axis=2, keepdims=True) * 8)
    P[:, :, 0] += 8 - P.sum(axis=2)
    P /= 8
    R_ass = rng.uniform(-1, 1, size=(3, 7, 7))
    R, reward = {
        "s": (R_ass[0, :, 0], lambda s, a, t: R_ass[0, s, 0]),
        "sa": (R_ass[:, :, 0].T, lambda s, a, t: R_ass[a, s, 0]),
        "ass": (R_ass, lambda s, a, t: R_ass[a, s, t]),
        "sparse": ([sp.csr_matrix(m) for m in R_ass],
                   lambda s, a, t: R_ass[a, s, t]),
    }[convention]
    np.random.seed(5)
    Q, means = reference_q_learning(P, reward, 0.9, 12345)
    after = np.random.random()
    np.random.seed(5)
    ql = mdp.QLearning(P, R, 0.9, n_iter=12345)
    ql.run()
    np.testing.assert_allclose(ql.Q, Q, rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(ql.mean_discrepancy, means, rtol=1e-12)
    assert len(ql.mean_discrepancy) == 123
    # numpy's global state moved on exactly as far as the reference moved it.
    assert np.random.random() == after


def test_bad_arguments_raise_as_pymdptoolbox_does():
    P, R = example.small()
    with pytest.raises(AssertionError):
        mdp.ValueIteration(P, R, 1.5)
    with pytest.raises(AssertionError):
        mdp.ValueIteration(P, R, 0.9, epsilon=0)
    with pytest.raises(AssertionError):
        mdp.RelativeValueIteration(P, R, max_iter=0)
    with pytest.raises(ValueError):
        mdp.PolicyIteration(P, R, 0.9, eval_type="exact")
    with pytest.raises(AssertionError):
        mdp.PolicyIteration(P, R, 0.9, policy0=[0, 2])
    with pytest.raises(mdptoolbox.error.InvalidError):
        mdp.ValueIteration(P, R[:1], 0.9)
    # Unchecked, a row that is not a distribution is refused when the model
    # is built, naming the place.
    with pytest.raises(ValueError, match=r"P: state 1, action 0: "
                       r"probabilities sum to 0.5"):
        mdp.ValueIteration(np.array([[[1, 0], [0.5, 0]], [[1, 0], [0, 1]]]),
                           R, 0.9, skip_check=True)


def test_thread_count_does_not_change_the_numbers(monkeypatch):
    # Above the sweeps' threshold for threads (20,000 stored transitions).
    num_states = 4000
    rng = np.random.default_rng(14)
    P = []
    for a in range(3):
        columns = rng.integers(0, num_states, size=(num_states, 3))
        weights = rng.random((num_states, 3)) + 0.1
        P.append(sp.csr_matrix(
            (weights.ravel() / np.repeat(weights.sum(axis=1), 3),
             columns.ravel(), np.arange(0, 3 * num_states + 1, 3)),
            shape=(num_states, num_states)))
    R = rng.uniform(-1, 1, size=(num_states, 3))
    answers = []
    for threads in (1, 2):
        monkeypatch.setattr(mdp, "threads", threads)
        vi = mdp.ValueIteration(P, R, 0.95, skip_check=True)
        vi.run()
        pim = mdp.PolicyIterationModified(P, R, 0.95, skip_check=True)
        pim.run()
        answers.append((vi.V, vi.policy, vi.iter, pim.V, pim.iter))
    assert answers[0] == answers[1]


def test_ctrl_c_stops_q_learning():
    P, R = example.forest(S=50)
    np.random.seed(0)
    state = np.random.get_state()
    ql = mdp.QLearning(P, R, 0.9, n_iter=10**9)  # minutes of work
    timer = threading.Timer(0.3, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        ql.run()
    timer.join()
    assert time.monotonic() - started < 30
    # numpy's state is left as it was.
    first = np.random.random()
    np.random.set_state(state)
    assert first == np.random.random()
