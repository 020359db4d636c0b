"""The simulated pilot study (``sdc pilot``): the real session server and rig components in lockstep on a
simulated clock, driven by simulated participants whose learning and questionnaire answers are models.

    from analysis.pilot import PilotSettings, run_pilot
    run_pilot("data/pilot-1", PilotSettings(participants=8, seed=1))
"""

from analysis.pilot.learning_model import LearningModel, assistance_of
from analysis.pilot.responses import ResponseModel
from analysis.pilot.runner import PilotResult, PilotSettings, pilot_study, run_pilot

__all__ = ["LearningModel", "PilotResult", "PilotSettings", "ResponseModel", "assistance_of", "pilot_study", "run_pilot"]
