#!/usr/bin/env python3
"""One value-iteration sweep of Bellman's Python module against the same
sweep written in numpy the way pymdptoolbox writes it, and the speed of
building a model from arrays (bench/README.md, "Python").

    PYTHONPATH=build/python python3 bench/python/vi_sweep.py [SIDE] [--quick]

The model is the benchmarks' random lake (side SIDE, default 256: 65,536
states, 4 actions), taken out of the module as pymdptoolbox's input: P as one
scipy.sparse CSR matrix per action, R as an (S, A) array. The numpy sweep is
pymdptoolbox's ValueIteration step, Q[a] = R[:, a] + gamma P[a] V for each
action, then V = max_a Q; the module's is `solve`'s value iteration, timed
per sweep as the difference of runs of 1 and 1 + K sweeps (so the one-off
costs of a solve cancel), on one thread as numpy's. Times are CPU seconds,
best of a few runs. The build rate is the input's bytes (indptr,
indices, data, and the rewards the builder derives per entry) over the time
of `from_arrays`, which has no Python loop over states.
"""

import argparse
import time

import numpy as np
import scipy.sparse

import bellman


def best_of(repeats, function):
    """The least CPU seconds of this process over `repeats` calls: on a
    shared machine the wall clock mostly counts the waits for a core, and
    the least is the run least disturbed by the rest of the machine. Every
    thread's time is counted, so a threaded sweep's figure is its total
    work, not its wall-clock time."""
    best = float("inf")
    for _ in range(repeats):
        started = time.process_time()
        function()
        best = min(best, time.process_time() - started)
    return best


def numpy_sweep(P, R, V, gamma):
    """pymdptoolbox's Bellman operator: one sparse product per action."""
    Q = np.empty((len(P), V.shape[0]))
    for a, matrix in enumerate(P):
        Q[a] = R[:, a] + gamma * matrix.dot(V)
    return Q.max(axis=0)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("side", nargs="?", type=int, default=256)
    parser.add_argument("--quick", action="store_true",
                        help="few repetitions, for a smoke test")
    options = parser.parse_args()
    repeats, sweeps = (2, 5) if options.quick else (5, 50)
    gamma = 0.9

    lake = bellman.load(random_size=options.side, hole_probability=0.1,
                        map_seed=1)
    S, A = lake.num_states, lake.num_actions
    # pymdptoolbox's input, owning its arrays as a user's would.
    P = [scipy.sparse.csr_matrix(m, copy=True)
         for m in bellman.transition_matrices(lake)]
    R = np.array(lake.expected_rewards).reshape(A, S).T.copy()
    terminal = np.flatnonzero(lake.terminal_flags)  # the goal: empty rows
    entries = sum(m.nnz for m in P)
    print(f"random lake {options.side}x{options.side}: {S} states, {A} "
          f"actions, {entries} entries")

    # Building: the bytes the builder reads, per second.
    built = bellman.from_arrays(P, R, terminal=terminal)
    assert built.num_entries == lake.num_entries
    seconds = best_of(repeats, lambda: bellman.from_arrays(P, R, terminal=terminal))
    input_bytes = sum(m.indptr.nbytes + m.indices.nbytes + m.data.nbytes
                      for m in P) + entries * 8 + R.nbytes
    print(f"from_arrays: {seconds * 1e3:.1f} ms for {input_bytes / 1e6:.1f} "
          f"MB, {input_bytes / 1e6 / seconds:.0f} MB/s")

    # The numpy sweep, from V = 0 as a first sweep would.
    V = np.zeros(S)
    numpy_seconds = best_of(repeats, lambda: numpy_sweep(P, R, V, gamma))

    # The module's sweep: runs of 1 and 1 + sweeps iterations, tolerance 0
    # so that every sweep runs.
    def run(iterations):
        return bellman.solve(built, "value-iteration", gamma=gamma,
                             tolerance=1e-300, max_iterations=iterations,
                             threads=1)
    bellman_seconds = (best_of(repeats, lambda: run(1 + sweeps)) -
                       best_of(repeats, lambda: run(1))) / sweeps
    # The two sweeps agree: the module's first sweep from V = 0 is the
    # numpy one (the terminal goal's row is empty in both).
    first = np.asarray(run(1).values)
    reference = numpy_sweep(P, R, np.zeros(S), gamma)
    assert np.max(np.abs(first - reference)) < 1e-12, "the sweeps differ"

    print(f"numpy sweep (pymdptoolbox's): {numpy_seconds * 1e3:.2f} ms")
    print(f"bellman sweep, 1 thread: {bellman_seconds * 1e3:.2f} ms, "
          f"{numpy_seconds / bellman_seconds:.1f}x faster")


if __name__ == "__main__":
    main()
