"""The solver's one error family."""


class SolverError(ValueError):
    """Bad input to the solver: the message names the parameter, the value and what is allowed."""
