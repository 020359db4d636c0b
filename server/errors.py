"""The server's one error family: every refusal of the session server, recorder and export.

All subclass :class:`ServerError` (a ``ValueError``, so ``sdc`` prints the message and exits 2); every
message names what was wrong and what is allowed.
"""

from __future__ import annotations


class ServerError(ValueError):
    """Base of the server's errors."""


class SessionError(ServerError):
    """A session directory or database that cannot be created, opened or resumed."""


class ParticipantError(ServerError):
    """An invalid, duplicate, unknown or withdrawn participant ID."""


class TrialStateError(ServerError):
    """An illegal trial transition, e.g. starting trial 3 while trial 2 runs."""


class ImmutableTrialError(TrialStateError):
    """An attempt to change a trial that has ended (completed, timed out, aborted, ...)."""


class QuestionnaireError(ServerError):
    """Questionnaire answers that are malformed, out of range, early or already given."""


class RecorderError(ServerError):
    """A per-trial log that cannot be opened, written or read."""


class ExportError(ServerError):
    """An export that cannot be written (target exists, outside the allowed place, ...)."""
