"""The exceptions of ``bellman.mdptoolbox``, as pymdptoolbox names them.

``util.check`` and the classes of ``mdp`` raise them for transition and
reward arrays that do not describe an MDP: ``SquareError`` (a transition
matrix that is not S x S), ``StochasticError`` (a row that does not sum to
1), ``NonNegativeError`` (a negative probability) and ``InvalidError``
(shapes that do not fit together). All derive from ``Error``; the message
starts with "PyMDPToolbox - ", as pymdptoolbox's do.
"""


class Error(Exception):
    """Base class of the toolbox's exceptions; ``message`` holds the text."""

    default_msg = ""

    def __init__(self, msg=None):
        self.message = "PyMDPToolbox - " + (self.default_msg if msg is None
                                            else str(msg))
        super().__init__(self.message)

    def __str__(self):
        return self.message


class InvalidError(Error):
    """P and R do not describe an MDP: shapes or sizes that disagree."""

    def __init__(self, msg):
        super().__init__(msg)


class NonNegativeError(Error):
    """A transition matrix holds a negative probability."""

    default_msg = "The transition probability matrix is negative."


class SquareError(Error):
    """A transition matrix is not square."""

    default_msg = "The transition probability matrix is not square."


class StochasticError(Error):
    """A row of a transition matrix does not sum to 1."""

    default_msg = "The transition probability matrix is not stochastic."
