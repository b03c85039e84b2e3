"""Importers: other agents' recorded runs as alpha-trace traces (``alpha-trace import``)."""

from recorder.importers.osworld import ImportedTrace, action_text, import_osworld, import_task, task_events, trace_path
from recorder.importers.osworld_tree import (NotAResultsTreeError, OSWorldImportError, ResultsNotFoundError, TaskRun,
                                            find_task_dirs, read_task)

# What a user imports; the other names above stay importable from here (recorder and the tests use them).
__all__ = ["import_osworld", "import_task", "ImportedTrace", "OSWorldImportError", "NotAResultsTreeError",
           "ResultsNotFoundError"]
