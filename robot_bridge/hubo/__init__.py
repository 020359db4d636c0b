"""The Hubo bridge: device-side safety and sibling backends (``sim``, ``real``) chosen by config.

    from robot_bridge.hubo import HuboBridge, SimHubo, load_joint_limits
"""

from robot_bridge.hubo.backends import DeviceState, HuboBackend, RealHubo, SimHubo
from robot_bridge.hubo.bridge import HuboBridge
from robot_bridge.hubo.errors import DeviceError, HuboError
from robot_bridge.hubo.factory import make_hubo_backend
from robot_bridge.hubo.limits import JointLimits, load_joint_limits, load_start_q
from robot_bridge.hubo.safety import SafeTarget, SafetyFilter

__all__ = [
    "DeviceError",
    "DeviceState",
    "HuboBackend",
    "HuboBridge",
    "HuboError",
    "JointLimits",
    "RealHubo",
    "SafeTarget",
    "SafetyFilter",
    "SimHubo",
    "load_joint_limits",
    "load_start_q",
    "make_hubo_backend",
]
