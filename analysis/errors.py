"""The error family of ``analysis``: one class, a ValueError (the CLI prints it as ``sdc analyze: error: ...``)."""


class AnalysisError(ValueError):
    """A session directory that cannot be analysed; the message says which file and why."""
