"""The bus's one error family: every problem with keys, payloads, configuration or transport."""


class BusError(ValueError):
    """Base of the bus errors; the message names what was wrong and what is allowed."""


class KeyExprError(BusError):
    """A rig name, role, node name or key expression that is not allowed."""


class WireError(BusError):
    """A payload that cannot be encoded or decoded: bad magic, version, length, shape or value."""


class RigConfigError(BusError):
    """A rig configuration file or field that is missing or invalid."""


class TransportError(BusError):
    """The transport failed or was used after close."""
