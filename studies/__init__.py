"""Study definitions as data files (``*.yaml`` here) and their validated schema."""

from studies.schema import StudyModel, TaskModel, TrialSetting
from studies.study import DEFAULT_STUDY, Study, StudyError, known_studies, load_study

__all__ = ["DEFAULT_STUDY", "Study", "StudyError", "StudyModel", "TaskModel", "TrialSetting", "known_studies", "load_study"]
