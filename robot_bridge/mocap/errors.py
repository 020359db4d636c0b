"""The mocap bridge's error family."""


class MocapError(ValueError):
    """Bad mocap configuration or input (backend, host, replay file); the message names what and what is allowed."""
