"""pymdptoolbox's MDP algorithms over Bellman's C++ sweeps.

The classes take pymdptoolbox's arguments with its defaults and keep its
attributes (``V``, ``policy``, ``iter``, ``time``, ``average_reward``, ``P``,
``R``, ``S``, ``A``, ...), its stopping rules and so its iteration counts:

- ``ValueIteration``: stops when the span of V_{n+1} - V_n is below
  epsilon (1 - discount) / discount (epsilon when discount = 1); for
  discount < 1, ``max_iter`` is replaced by Puterman's bound (Theorem 6.6.6)
  computed from P and the first backup's span.
- ``ValueIterationGS``: the same rule on in-place (Gauss-Seidel) sweeps in
  the state order 0 .. S-1, then one more sweep that picks the policy.
- ``PolicyIteration``: stops when the greedy policy is unchanged, or after
  ``max_iter`` iterations; ``eval_type`` "matrix" (0) solves for V^pi,
  "iterative" (1) sweeps until the sup-norm change is below
  1e-4 (1 - discount) / discount or 10000 sweeps.
- ``PolicyIterationModified``: a backup, then (unless the span of the change
  is below the threshold above, with ``epsilon``) ``max_iter`` evaluation
  sweeps at most, stopping at a change below that threshold.
- ``RelativeValueIteration``: undiscounted backups less the last state's
  value, until the span of the change is below epsilon or ``max_iter``;
  ``average_reward`` is the gain plus the smallest change.
- ``FiniteHorizon``: N backward backups; ``V`` is (S, N+1), ``policy`` (S, N).
- ``LP``: V* by Bellman's LP planner, then one backup (V and policy from it).
- ``QLearning``: pymdptoolbox's Q-learning, run in C++ on numpy's global
  random state (its MT19937 continued there and handed back), drawing what
  pymdptoolbox draws, in its order: the same Q for the same seed.

Ties go to the first maximal action, as numpy's argmax breaks them. After
``run()``, ``V`` and ``policy`` are tuples except in ``FiniteHorizon``.
Every state is an ordinary state: a row of P that sums to 1 is all it
needs, absorbing self-loops and all-zero rewards included. The model is
built once from P (bellman.from_arrays, no Python loop per state); each
iteration is one C++ call, on ``threads`` threads (module attribute, 0:
every core; the numbers do not depend on it). Unlike pymdptoolbox, rewards
must be finite (the model builder refuses NaN and infinities, naming the
place), and with ``skip_check`` a row of P that is not a distribution is
refused by the builder rather than computed with.
"""

import math as _math
import time as _time

import numpy as _np
import scipy.sparse as _sp

from bellman import _bellman
from bellman import from_arrays as _from_arrays
from bellman import solve as _solve
from bellman.mdptoolbox import util as _util

_MSG_STOP_MAX_ITER = ("Iterating stopped due to maximum number of iterations "
                      "condition.")
_MSG_STOP_EPSILON_OPTIMAL_POLICY = ("Iterating stopped, epsilon-optimal "
                                    "policy found.")
_MSG_STOP_EPSILON_OPTIMAL_VALUE = ("Iterating stopped, epsilon-optimal value "
                                   "function found.")
_MSG_STOP_UNCHANGING_POLICY = "Iterating stopped, unchanging policy found."

# The sweeps' threads, read when a model is first run (pymdptoolbox's
# classes take no such argument): 0 is every core, as `bellman solve
# --threads 0`; the numbers do not depend on it. On a machine whose cores are
# busy with other work, 1 avoids waiting for a time slice each sweep.
threads = 0


def _computeDimensions(transition):
    """(S, A) of a transition argument: an (A, S, S) array or A matrices."""
    A = len(transition)
    ndim = getattr(transition, "ndim", None)
    if ndim == 3 and transition.dtype != object:
        return transition.shape[1], A
    return transition[0].shape[0], A


def _printVerbosity(iteration, variation):
    if isinstance(variation, float):
        print("{:>10}{:>12f}".format(iteration, variation))
    elif isinstance(variation, int):
        print("{:>10}{:>12d}".format(iteration, variation))
    else:
        print("{:>10}{:>12}".format(iteration, variation))


def _state_vector(values, num_states, name):
    """``values`` as a float64 vector of S entries ((S,), (S, 1) or (1, S))."""
    array = _np.array(values, dtype=_np.float64)
    if array.size != num_states:
        raise ValueError(f"{name} must be a vector of length S = "
                         f"{num_states}, got shape {array.shape}")
    return array.reshape(num_states)


class MDP(object):
    """A Markov decision problem (pymdptoolbox's base class).

    ``transitions``: an (A, S, S) array, or A (S, S) matrices (a list, tuple,
    dict or object array of numpy arrays or matrices or scipy.sparse
    matrices). ``reward``: (S,), (S, A), (A, S, S), or A (S, S) matrices
    (dense or sparse). ``discount`` in ]0, 1] (None where unused),
    ``epsilon`` > 0 and ``max_iter`` > 0 (None where unused); ``skip_check``
    skips ``util.check``. ``P`` holds the A matrices as given and ``R`` the
    A vectors r(., a).
    """

    def __init__(self, transitions, reward, discount, epsilon, max_iter,
                 skip_check=False):
        if discount is not None:
            self.discount = float(discount)
            assert 0.0 < self.discount <= 1.0, (
                "Discount rate must be in ]0; 1]")
            if self.discount == 1:
                print("WARNING: check conditions of convergence. With no "
                      "discount, convergence can not be assumed.")
        if max_iter is not None:
            self.max_iter = int(max_iter)
            assert self.max_iter > 0, (
                "The maximum number of iterations must be greater than 0.")
        if epsilon is not None:
            self.epsilon = float(epsilon)
            assert self.epsilon > 0, "Epsilon must be greater than 0."
        if not skip_check:
            _util.check(transitions, reward)
        self.S, self.A = _computeDimensions(transitions)
        self.P = self._computeTransition(transitions)
        self.R = self._computeReward(reward, transitions)
        self.verbose = False
        self.time = None
        self.iter = 0
        self.V = None
        self.policy = None
        self._kernel_model = None

    def __repr__(self):
        P_repr = "P: \n"
        R_repr = "R: \n"
        for a in range(self.A):
            P_repr += repr(self.P[a]) + "\n"
            R_repr += repr(self.R[a]) + "\n"
        return P_repr + "\n" + R_repr

    def _kernel(self):
        """The C++ model of P with r(s,a) = R, built on first use."""
        if self._kernel_model is None:
            rewards_a_s = _np.empty((self.A, self.S))
            for a in range(self.A):
                rewards_a_s[a] = _np.asarray(self.R[a],
                                             dtype=_np.float64).reshape(self.S)
            model = _from_arrays(list(self.P), rewards_a_s.T)
            self._kernel_model = _bellman._ToolboxKernel(
                model, rewards_a_s.ravel(), threads)
            self._bellman_model = model
        return self._kernel_model

    def _bellmanOperator(self, V=None):
        """(policy, value) of one Bellman backup of V (default self.V): the
        first maximal action of r(s,a) + discount P(.|s,a).V and its value."""
        if V is None:
            V = self.V
        else:
            try:
                assert V.shape in ((self.S,), (1, self.S)), (
                    "V is not the right shape (Bellman operator).")
            except AttributeError:
                raise TypeError("V must be a numpy array or matrix.") from None
        value = _np.empty(self.S)
        policy = _np.empty(self.S, dtype=_np.int32)
        self._kernel().greedy(_np.asarray(V).reshape(self.S), self.discount,
                              0.0, value, policy)
        return policy.astype(_np.intp), value

    def _computeTransition(self, transition):
        return tuple(transition[a] for a in range(self.A))

    def _computeReward(self, reward, transition):
        """R as A vectors r(., a): a vector reward is shared by the actions,
        an (S, A) array split by column, and per-transition rewards summed
        against P: r(s,a) = sum_s' P(s'|s,a) R[a][s, s']."""
        ndim = getattr(reward, "ndim", None)
        if ndim == 1 and getattr(reward, "dtype", None) != object:
            return self._computeVectorReward(reward)
        if ndim == 2:
            return self._computeArrayReward(reward)
        if (ndim is not None and ndim != 1) or len(reward) == self.A:
            return tuple(self._computeMatrixReward(reward[a], self.P[a])
                         for a in range(self.A))
        return self._computeVectorReward(reward)

    def _computeVectorReward(self, reward):
        if _sp.issparse(reward):
            raise NotImplementedError
        r = _np.array(reward).reshape(self.S)
        return tuple(r for a in range(self.A))

    def _computeArrayReward(self, reward):
        if _sp.issparse(reward):
            reward = reward.toarray()
        return tuple(_np.array(reward[:, a]).reshape(self.S)
                     for a in range(self.A))

    def _computeMatrixReward(self, reward, transition):
        if _sp.issparse(reward):
            return _np.asarray(reward.multiply(transition).sum(1)).reshape(
                self.S)
        if _sp.issparse(transition):
            return _np.asarray(transition.multiply(reward).sum(1)).reshape(
                self.S)
        return _np.asarray(_np.multiply(transition, reward).sum(1)).reshape(
            self.S)

    def _startRun(self):
        if self.verbose:
            _printVerbosity("Iteration", "Variation")
        self.time = _time.time()

    def _endRun(self):
        self.V = tuple(self.V.tolist())
        try:
            self.policy = tuple(self.policy.tolist())
        except AttributeError:
            self.policy = tuple(self.policy)
        self.time = _time.time() - self.time

    def _stops(self, variation, threshold):
        """The value iterations' rule, with its progress row and message:
        stop once the variation is below the threshold, or at max_iter."""
        if self.verbose:
            _printVerbosity(self.iter, variation)
        if variation < threshold:
            if self.verbose:
                print(_MSG_STOP_EPSILON_OPTIMAL_POLICY)
            return True
        if self.iter == self.max_iter:
            if self.verbose:
                print(_MSG_STOP_MAX_ITER)
            return True
        return False

    def run(self):
        """Implemented by each algorithm."""
        raise NotImplementedError("You should create a run() method.")

    def setSilent(self):
        """Turn the progress table off."""
        self.verbose = False

    def setVerbose(self):
        """Print a progress table while running."""
        self.verbose = True


class FiniteHorizon(MDP):
    """Backward induction over ``N`` periods (> 0), with terminal reward
    ``h`` (default 0). ``V`` is (S, N+1): V[:, n] is the optimal value with
    N - n periods to go, V[:, N] = h; ``policy`` is (S, N). No ``iter``."""

    def __init__(self, transitions, reward, discount, N, h=None,
                 skip_check=False):
        self.N = int(N)
        assert self.N > 0, "N must be greater than 0."
        MDP.__init__(self, transitions, reward, discount, None, None,
                     skip_check=skip_check)
        del self.iter
        self.V = _np.zeros((self.S, N + 1))
        self.policy = _np.empty((self.S, N), dtype=int)
        if h is not None:
            self.V[:, N] = h

    def run(self):
        self.time = _time.time()
        for n in range(self.N):
            W, X = self._bellmanOperator(self.V[:, self.N - n])
            stage = self.N - n - 1
            self.V[:, stage] = X
            self.policy[:, stage] = W
            if self.verbose:
                print("stage: %s, policy: %s" % (
                    stage, self.policy[:, stage].tolist()))
        self.time = _time.time() - self.time


class LP(MDP):
    """V* by linear programming (Bellman's LP planner and backend, instead
    of pymdptoolbox's cvxopt), then one backup: ``V`` and ``policy`` are
    that backup's."""

    def __init__(self, transitions, reward, discount, skip_check=False):
        MDP.__init__(self, transitions, reward, discount, None, None,
                     skip_check=skip_check)

    def run(self):
        self.time = _time.time()
        self._kernel()
        solution = _solve(self._bellman_model, "lp", gamma=self.discount)
        self.V = _np.array(solution.values)
        self.policy, self.V = self._bellmanOperator()
        self.time = _time.time() - self.time
        self.V = tuple(self.V.tolist())
        self.policy = tuple(self.policy.tolist())


# pymdptoolbox's name for it.
_LP = LP


class PolicyIteration(MDP):
    """Policy iteration. ``policy0``: the starting policy (default: the
    greedy policy of the immediate rewards); ``max_iter`` 1000;
    ``eval_type`` 0 or "matrix" (exact evaluation), 1 or "iterative"."""

    def __init__(self, transitions, reward, discount, policy0=None,
                 max_iter=1000, eval_type=0, skip_check=False):
        MDP.__init__(self, transitions, reward, discount, None, max_iter,
                     skip_check=skip_check)
        if policy0 is None:
            self.policy, _ = self._bellmanOperator(_np.zeros(self.S))
        else:
            policy0 = _np.array(policy0)
            assert policy0.shape in ((self.S,), (self.S, 1), (1, self.S)), (
                "'policy0' must a vector with length S.")
            policy0 = policy0.reshape(self.S)
            msg = "'policy0' must be a vector of integers between 0 and A-1."
            assert not _np.mod(policy0, 1).any(), msg
            assert (policy0 >= 0).all(), msg
            assert (policy0 < self.A).all(), msg
            self.policy = policy0
        self.V = _np.zeros(self.S)
        if eval_type in (0, "matrix"):
            self.eval_type = "matrix"
        elif eval_type in (1, "iterative"):
            self.eval_type = "iterative"
        else:
            raise ValueError("'eval_type' should be '0' for matrix evaluation "
                             "or '1' for iterative evaluation. The strings "
                             "'matrix' and 'iterative' can also be used.")

    def _policy_actions(self):
        return _np.ascontiguousarray(self.policy, dtype=_np.int32).reshape(
            self.S)

    def _computePpolicyPRpolicy(self):
        """(P_pi, R_pi): the dense S x S transition matrix of the policy and
        its reward vector."""
        Ppolicy = _np.zeros((self.S, self.S))
        Rpolicy = _np.zeros(self.S)
        policy = _np.asarray(self.policy).reshape(self.S)
        for a in range(self.A):
            rows = _np.flatnonzero(policy == a)
            if rows.size == 0:
                continue
            chosen = self.P[a][rows, :]
            Ppolicy[rows, :] = (chosen.toarray() if _sp.issparse(chosen)
                                else _np.asarray(chosen))
            Rpolicy[rows] = _np.asarray(self.R[a]).reshape(self.S)[rows]
        return Ppolicy, Rpolicy

    def _evalPolicyIterative(self, V0=0, epsilon=0.0001, max_iter=10000):
        """V = R_pi + discount P_pi V from V0 until the sup-norm change is
        below epsilon (1 - discount) / discount or max_iter sweeps."""
        if hasattr(V0, "shape"):
            assert V0.shape in ((self.S,), (self.S, 1), (1, self.S)), (
                "'V0' must be a vector of length S.")
            start = _state_vector(V0, self.S, "V0")
        elif _np.isscalar(V0) and V0 == 0:
            start = _np.zeros(self.S)
        else:
            start = _state_vector(V0, self.S, "V0")
        threshold = ((1 - self.discount) / self.discount) * epsilon
        values, changes = self._kernel().evaluate_iteratively(
            self._policy_actions(), start, self.discount, threshold,
            int(max_iter))
        if self.verbose:
            _printVerbosity("Iteration", "V variation")
            for sweep, change in enumerate(changes, 1):
                _printVerbosity(sweep, change)
            print(_MSG_STOP_EPSILON_OPTIMAL_VALUE if changes[-1] < threshold
                  else _MSG_STOP_MAX_ITER)
        self.V = values

    def _evalPolicyMatrix(self):
        """V^pi, solving (I - discount P_pi) V = R_pi (sparse LU)."""
        self.V = self._kernel().evaluate_exactly(self._policy_actions(),
                                                 self.discount)

    def run(self):
        self._startRun()
        while True:
            self.iter += 1
            if self.eval_type == "matrix":
                self._evalPolicyMatrix()
            elif self.eval_type == "iterative":
                self._evalPolicyIterative()
            policy_next, _ = self._bellmanOperator()
            n_different = int((policy_next != _np.asarray(
                self.policy).reshape(self.S)).sum())
            if self.verbose:
                _printVerbosity(self.iter, n_different)
            if n_different == 0:
                if self.verbose:
                    print(_MSG_STOP_UNCHANGING_POLICY)
                break
            if self.iter == self.max_iter:
                if self.verbose:
                    print(_MSG_STOP_MAX_ITER)
                break
            self.policy = policy_next
        self._endRun()


class PolicyIterationModified(PolicyIteration):
    """Modified policy iteration: ``epsilon`` 0.01; ``max_iter`` 10 bounds
    each partial evaluation (the outer loop stops only on the span rule)."""

    def __init__(self, transitions, reward, discount, epsilon=0.01,
                 max_iter=10, skip_check=False):
        PolicyIteration.__init__(self, transitions, reward, discount, None,
                                 max_iter, 1, skip_check=skip_check)
        self.epsilon = float(epsilon)
        assert epsilon > 0, "'epsilon' must be greater than 0."
        if self.discount != 1:
            self.thresh = self.epsilon * (1 - self.discount) / self.discount
        else:
            self.thresh = self.epsilon
        if self.discount == 1:
            self.V = _np.zeros(self.S)
        else:
            Rmin = min(_np.min(r) for r in self.R)
            self.V = 1 / (1 - self.discount) * Rmin * _np.ones((self.S,))

    def run(self):
        self._startRun()
        while True:
            self.iter += 1
            self.policy, Vnext = self._bellmanOperator()
            variation = _util.getSpan(Vnext - self.V)
            if self.verbose:
                _printVerbosity(self.iter, variation)
            self.V = Vnext
            if variation < self.thresh:
                break
            is_verbose = self.verbose
            self.setSilent()
            self._evalPolicyIterative(self.V, self.epsilon, self.max_iter)
            if is_verbose:
                self.setVerbose()
        self._endRun()


class QLearning(MDP):
    """Q-learning over ``n_iter`` (>= 10000) simulated steps, as
    pymdptoolbox runs it: a new random start every 100 steps, the greedy
    action with probability 1 - 1/log(n + 2), step size 1/sqrt(n + 2). Draws
    come from numpy's global random state, in pymdptoolbox's order, and
    leave it where pymdptoolbox leaves it. ``Q`` is (S, A);
    ``mean_discrepancy`` the mean |dQ| of each 100 steps. ``R`` may also be
    r(s,a,s') (A, S, S) or A sparse matrices."""

    def __init__(self, transitions, reward, discount, n_iter=10000,
                 skip_check=False):
        self.max_iter = int(n_iter)
        assert self.max_iter >= 10000, "'n_iter' should be greater than 10000."
        if not skip_check:
            _util.check(transitions, reward)
        self.S, self.A = _computeDimensions(transitions)
        self.P = self._computeTransition(transitions)
        self.R = reward
        self.discount = discount
        self.Q = _np.zeros((self.S, self.A))
        self.mean_discrepancy = []
        self.verbose = False
        self.time = None
        self.V = None
        self.policy = None

    def _model_with_rewards(self):
        """P with R's r(s,a,s') on each transition, for the simulation."""
        R = self.R
        if _sp.issparse(R):
            R = R.toarray()
        ndim = getattr(R, "ndim", None)
        per_action = not (ndim in (2, 3) or (ndim == 1 and R.dtype != object))
        if per_action and len(R) == self.A and len(
                getattr(R[0], "shape", ())) == 2:
            R = [R[a] for a in range(self.A)]
        elif per_action:
            R = _np.asarray(R)
        return _from_arrays(list(self.P), R)

    def run(self):
        self.time = _time.time()
        if not isinstance(self.Q, _np.ndarray) or not (
                self.Q.flags.c_contiguous and self.Q.dtype == _np.float64):
            self.Q = _np.array(self.Q, dtype=_np.float64, order="C")
        state = _np.random.get_state()
        key = _np.array(state[1], dtype=_np.uint32)
        changes, position = _bellman._toolbox_q_learning(
            self._model_with_rewards(), float(self.discount), self.max_iter,
            self.Q, key, int(state[2]))
        _np.random.set_state((state[0], key, position) + tuple(state[3:]))
        blocks = len(changes) // 100
        self.mean_discrepancy.extend(
            changes[:blocks * 100].reshape(blocks, 100).mean(axis=1))
        self.V = self.Q.max(axis=1)
        self.policy = self.Q.argmax(axis=1)
        self._endRun()


class RelativeValueIteration(MDP):
    """Relative value iteration for the average reward: ``epsilon`` 0.01,
    ``max_iter`` 1000. ``average_reward`` is the gain estimate; ``V`` the
    relative values of the last accepted iteration."""

    def __init__(self, transitions, reward, epsilon=0.01, max_iter=1000,
                 skip_check=False):
        MDP.__init__(self, transitions, reward, None, epsilon, max_iter,
                     skip_check=skip_check)
        self.epsilon = epsilon
        self.discount = 1
        self.V = _np.zeros(self.S)
        self.gain = 0
        self.average_reward = None

    def run(self):
        self._startRun()
        kernel = self._kernel()
        Vnext = _np.empty(self.S)
        policy = _np.empty(self.S, dtype=_np.int32)
        while True:
            self.iter += 1
            largest, smallest = kernel.greedy(self.V, 1.0, self.gain, Vnext,
                                              policy)
            self.policy = policy.astype(_np.intp)
            if self._stops(largest - smallest, self.epsilon):
                self.average_reward = self.gain + smallest
                break
            self.V, Vnext = Vnext, self.V
            self.gain = float(self.V[self.S - 1])
        self._endRun()


class ValueIteration(MDP):
    """Value iteration: ``epsilon`` 0.01; ``max_iter`` 1000, replaced by
    Puterman's bound when discount < 1; ``initial_value`` 0 or a vector."""

    def __init__(self, transitions, reward, discount, epsilon=0.01,
                 max_iter=1000, initial_value=0, skip_check=False):
        MDP.__init__(self, transitions, reward, discount, epsilon, max_iter,
                     skip_check=skip_check)
        self._set_initial_value(initial_value)
        if self.discount < 1:
            self._boundIter(epsilon)
            self.thresh = epsilon * (1 - self.discount) / self.discount
        else:
            self.thresh = epsilon

    def _set_initial_value(self, initial_value):
        if _np.isscalar(initial_value) and initial_value == 0:
            self.V = _np.zeros(self.S)
        else:
            assert len(initial_value) == self.S, (
                "The initial value must be a vector of length S.")
            self.V = _state_vector(initial_value, self.S, "initial_value")

    def _boundIter(self, epsilon):
        """max_iter = ceil(log(thresh / span(T V - V)) / log(discount k)),
        k = 1 - sum_j min_{s,a} P(j|s,a) (Puterman, Theorem 6.6.6 and
        Proposition 6.6.5)."""
        k = 1 - self._kernel().column_minima().sum()
        _, value = self._bellmanOperator()
        span = _util.getSpan(value - self.V)
        thresh = epsilon * (1 - self.discount) / self.discount
        if span == 0:
            # V is a fixed point: the first iteration's change is 0.
            self.max_iter = 1
        elif self.discount * k == 0:
            # Every row is the same distribution: the second change is
            # constant across states, of span 0.
            self.max_iter = 2
        else:
            bound = _math.log(thresh / span) / _math.log(self.discount * k)
            self.max_iter = int(_math.ceil(bound))

    def run(self):
        self._startRun()
        kernel = self._kernel()
        V = _np.array(self.V, dtype=_np.float64).reshape(self.S)
        Vnext = _np.empty(self.S)
        policy = _np.empty(self.S, dtype=_np.int32)
        while True:
            self.iter += 1
            largest, smallest = kernel.greedy(V, self.discount, 0.0, Vnext,
                                              policy)
            V, Vnext = Vnext, V
            if self._stops(largest - smallest, self.thresh):
                break
        self.V = V
        self.policy = policy.astype(_np.intp)
        self._endRun()


class ValueIterationGS(ValueIteration):
    """Gauss-Seidel value iteration (states updated in place, in the order
    0 .. S-1): ``epsilon`` 0.01; ``max_iter`` 10, replaced by value
    iteration's bound when discount < 1."""

    def __init__(self, transitions, reward, discount, epsilon=0.01,
                 max_iter=10, initial_value=0, skip_check=False):
        ValueIteration.__init__(self, transitions, reward, discount, epsilon,
                                max_iter, initial_value, skip_check)

    def run(self):
        self._startRun()
        kernel = self._kernel()
        V = _np.array(self.V, dtype=_np.float64).reshape(self.S)
        while True:
            self.iter += 1
            largest, smallest = kernel.gauss_seidel(self.discount, V)
            if self._stops(largest - smallest, self.thresh):
                break
        # pymdptoolbox picks the policy in one more in-place sweep.
        policy = _np.empty(self.S, dtype=_np.int32)
        kernel.gauss_seidel(self.discount, V, policy)
        self.V = V
        self.policy = [int(a) for a in policy]
        self._endRun()
