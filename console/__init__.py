"""The experimenter console (viser): a thin view over ``server/`` and the rig's bus.

    from console import ConsoleApp, ConsoleConfig
    with ConsoleApp.open("data/demo-session", transport, keys, ConsoleConfig(port=8080)) as app:
        print(app.url, app.participant_url)

The console shows the live 3D scene (the Hubo arm from ``robot/state``; the task's objects and
idealized curves; the SDC curve, particles, hand and projected goal from ``solver/state``) and the
panels: participant (register/pick, condition, task order), trial (start with the 5 s spoken
countdown, clock, stop, abort, E-STOP, gripper, marks, notes, the list of trials), health (rates,
latency, live processes, alarms), the questionnaire after the three tasks, and the export download.
It makes no study decision of its own: the session server does.
"""

from console.app import ConsoleApp
from console.config import SPEECH_MODES, ConsoleConfig, exposure_warning
from console.console import Console
from console.display_text import Display, clock_text, countdown_number
from console.errors import ConsoleError
from console.participant_view import ParticipantView
from console.rig_link import EXPECTED_NODES, RigLink
from console.speech import Speaker

__all__ = [
    "EXPECTED_NODES", "SPEECH_MODES", "Console", "ConsoleApp", "ConsoleConfig", "ConsoleError", "Display",
    "ParticipantView", "RigLink", "Speaker", "clock_text", "countdown_number", "exposure_warning",
]
