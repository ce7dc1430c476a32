"""A drop-in for pymdptoolbox over Bellman's C++ kernels.

Code written for pymdptoolbox runs unchanged with::

    import bellman.mdptoolbox as mdptoolbox
    P, R = mdptoolbox.example.forest()
    vi = mdptoolbox.mdp.ValueIteration(P, R, 0.96)
    vi.run()
    vi.V, vi.policy, vi.iter    # pymdptoolbox's numbers and iteration count

The modules are pymdptoolbox's: ``mdp`` (the algorithms), ``example``
(forest, rand, small), ``util`` (check and helpers) and ``error`` (the
exceptions ``util.check`` raises). The classes keep pymdptoolbox's
arguments, defaults, attributes, stopping rules and tie-breaking (the first
maximal action); each iteration is one C++ sweep of Bellman's, so the
iteration counts are pymdptoolbox's and a sweep costs what Bellman's does.
"""

from bellman.mdptoolbox import error, example, mdp, util

__all__ = ["error", "example", "mdp", "util"]
