"""The console's panels, one per file: participant, trial control, trial list, replay, health, questionnaire, export."""

from console.panels.export import ExportPanel
from console.panels.health import HealthPanel
from console.panels.participants import ParticipantPanel
from console.panels.questionnaire import QuestionnairePanel
from console.panels.replay import ReplayPanel
from console.panels.trial_control import TrialControlPanel
from console.panels.trial_list import TrialListPanel

__all__ = ["ExportPanel", "HealthPanel", "ParticipantPanel", "QuestionnairePanel", "ReplayPanel", "TrialControlPanel", "TrialListPanel"]
