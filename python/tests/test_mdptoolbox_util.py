"""bellman.mdptoolbox's examples, checks and errors against pymdptoolbox's
documented shapes, dtypes and numbers."""

import re

import numpy as np
import pytest
import scipy.sparse as sp

from bellman.mdptoolbox import error, example, util


def test_forest_is_the_documented_matrices():
    P, R = example.forest()
    np.testing.assert_array_equal(P, [[[0.1, 0.9, 0], [0.1, 0, 0.9],
                                       [0.1, 0, 0.9]],
                                      [[1, 0, 0], [1, 0, 0], [1, 0, 0]]])
    np.testing.assert_array_equal(R, [[0, 0], [0, 1], [4, 2]])
    assert P.dtype == np.float64 and R.dtype == np.float64
    P_sparse, R_sparse = example.forest(is_sparse=True)
    assert len(P_sparse) == 2
    assert all(sp.isspmatrix_csr(m) for m in P_sparse)
    assert P_sparse[0].nnz == 6 and P_sparse[1].nnz == 3
    assert P_sparse[0].dtype == np.float64
    assert np.issubdtype(P_sparse[1].dtype, np.integer)
    for a in range(2):
        np.testing.assert_array_equal(P_sparse[a].toarray(), P[a])
    np.testing.assert_array_equal(R_sparse, R)


@pytest.mark.parametrize("S, r1, r2, p", [(2, 1, 1, 0.0), (10, 5, 3, 0.2),
                                          (7, 4, 2, 1.0)])
def test_forest_rows_and_rewards(S, r1, r2, p):
    P, R = example.forest(S, r1, r2, p)
    assert P.shape == (2, S, S) and R.shape == (S, 2)
    for s in range(S):
        wait = np.zeros(S)
        wait[0] += p
        wait[min(s + 1, S - 1)] += 1 - p
        np.testing.assert_array_equal(P[0, s], wait)
        np.testing.assert_array_equal(P[1, s], np.eye(S)[0])
    assert R[S - 1, 0] == r1 and R[S - 1, 1] == r2
    assert R[0, 1] == 0 and (R[1:S - 1, 1] == 1).all()
    assert (R[:S - 1, 0] == 0).all()
    util.check(P, R)
    util.check(example.forest(S, r1, r2, p, is_sparse=True)[0], R)


@pytest.mark.parametrize("options", [{"S": 1}, {"r1": 0}, {"r2": 0},
                                     {"p": -0.1}, {"p": 1.1}])
def test_forest_refuses_what_pymdptoolbox_refuses(options):
    with pytest.raises(AssertionError):
        example.forest(**options)


def test_rand_is_pymdptoolbox_draw_for_draw():
    # The docstring's rand(4, 3) after numpy.random.seed(0), printed to 8
    # decimals: the first row of each action's P and R.
    np.random.seed(0)
    P, R = example.rand(4, 3)
    assert P.shape == (3, 4, 4) and R.shape == (3, 4, 4)
    np.testing.assert_allclose(P[0, 0], [0.21977283, 0.14889403, 0.30343592,
                                         0.32789723], atol=5e-9)
    np.testing.assert_allclose(P[1, 3], [0.41299411, 0, 0.58369957,
                                         0.00330633], atol=5e-9)
    np.testing.assert_allclose(R[2, 1], [-0.9616136, -0.39685037, 0.32034707,
                                         -0.41984479], atol=5e-9)
    np.testing.assert_array_equal(P[2, 3], [0, 0, 1, 0])
    np.random.seed(0)
    P_sparse, R_sparse = example.rand(100, 5, is_sparse=True)
    assert len(P_sparse) == len(R_sparse) == 5
    assert P_sparse[0].nnz == R_sparse[0].nnz == 3296
    assert P_sparse[1].nnz == R_sparse[1].nnz
    util.check(P_sparse, R_sparse)


@pytest.mark.parametrize("is_sparse", [False, True])
def test_rand_keeps_to_the_mask_and_leaves_it_alone(is_sparse):
    mask = np.array([[1, 0, 0], [0, 0, 0], [1, 0, 1]])
    kept = mask.copy()
    np.random.seed(3)
    P, R = example.rand(3, 2, is_sparse=is_sparse, mask=mask)
    np.testing.assert_array_equal(mask, kept)
    dense = [m.toarray() if is_sparse else m for m in P]
    rewards = [m.toarray() if is_sparse else m for m in R]
    for a in range(2):
        allowed = (mask > 0) | (np.arange(3) == 1)[:, None]
        assert ((dense[a] > 0) <= allowed).all()
        # The empty row got one random state, the same for both actions.
        assert (dense[a][1] > 0).sum() == 1
        np.testing.assert_allclose(dense[a].sum(axis=1), 1, rtol=1e-15)
        assert ((rewards[a] != 0) <= (dense[a] > 0)).all()
        assert (np.abs(rewards[a]) <= 1).all()
    np.testing.assert_array_equal(dense[0][1] > 0, dense[1][1] > 0)


def test_rand_refuses_what_pymdptoolbox_refuses():
    with pytest.raises(AssertionError):
        example.rand(1, 2)
    with pytest.raises(AssertionError):
        example.rand(3, 1)
    with pytest.raises(AssertionError):
        example.rand(3, 2, mask=np.ones((3, 6, 9)))
    with pytest.raises(TypeError):
        example.rand(3, 2, mask=True)


def test_small_is_the_documented_model():
    P, R = example.small()
    np.testing.assert_array_equal(P, [[[0.5, 0.5], [0.8, 0.2]],
                                      [[0, 1], [0.1, 0.9]]])
    np.testing.assert_array_equal(R, [[5, 10], [-1, 2]])
    assert np.issubdtype(R.dtype, np.integer)


@pytest.mark.parametrize("make", [
    lambda m: m, lambda m: sp.csr_matrix(m), lambda m: m.tolist()])
def test_square_stochastic_non_negative(make):
    good = np.array([[0.25, 0.75], [1.0, 0.0]])
    assert util.isSquare(make(good)) and util.isStochastic(make(good))
    assert util.isNonNegative(make(good))
    util.checkSquareStochastic(make(good))
    with pytest.raises(error.SquareError):
        util.checkSquareStochastic(make(good[:1]))
    with pytest.raises(error.StochasticError):
        util.checkSquareStochastic(make(good * 0.9))
    # 10 machine epsilons is the tolerance: 1 + 20 eps is out.
    with pytest.raises(error.StochasticError):
        util.checkSquareStochastic(make(good + [[0, 20 * np.finfo(float).eps],
                                                [0, 0]]))
    with pytest.raises(error.NonNegativeError):
        util.checkSquareStochastic(make(np.array([[1.5, -0.5], [0, 1]])))
    with pytest.raises(error.StochasticError):
        util.checkSquareStochastic(make(np.array([[np.nan, 1], [0, 1]])))


def test_check_names_the_disagreement():
    P, R = example.small()
    util.check(P, R)
    util.check(P, R[:, 0])  # r(s) for every action
    util.check(list(P), [np.ones((2, 2))] * 2)
    cases = [
        (P[0], R, "shape (A, S, S)"),
        (P, R[:1], "number of states must agree in P and R: P has 2, R 1"),
        (P, np.ones((2, 3)), "number of actions must agree"),
        (P, np.ones((2, 2, 3)), "square with respect to states"),
        ([P[0], np.eye(3)], R, "S x S matrix"),
        (P, [np.eye(2), np.eye(3)], "S x S matrix"),
        (P, np.ones(5),
         "number of states must agree in P and R: P has 2, R 5"),
        (P, np.ones((2, 2, 2, 2)), "reward matrix R"),
    ]
    for transitions, rewards, words in cases:
        with pytest.raises(error.InvalidError,
                           match=re.escape(words)) as raised:
            util.check(transitions, rewards)
        assert str(raised.value).startswith("PyMDPToolbox - ")
        assert isinstance(raised.value, error.Error)
    with pytest.raises(error.StochasticError):
        util.check(P * 2, R)


def test_errors_carry_pymdptoolbox_messages():
    assert str(error.SquareError()) == (
        "PyMDPToolbox - The transition probability matrix is not square.")
    assert error.StochasticError().message.endswith("is not stochastic.")
    assert "negative" in str(error.NonNegativeError())
    assert str(error.InvalidError("bad")) == "PyMDPToolbox - bad"
    for cls in (error.InvalidError, error.NonNegativeError, error.SquareError,
                error.StochasticError):
        assert issubclass(cls, error.Error) and issubclass(cls, Exception)


def test_get_span():
    assert util.getSpan(np.array([3.0, -1.0, 2.5])) == 4.0
    assert util.getSpan(np.array([7.0])) == 0.0
