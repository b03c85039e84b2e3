"""The paper's code agent: ``call_code_agent('instruction')`` runs a bounded loop of ``code`` calls whose
programs execute in the environment's code surface (the simulator's shell, OSWorld's controller)."""

from alpha_trace.code.agent import STOPS, CodeAgentResult, run_code_agent
from alpha_trace.code.programs import (MAX_CODE_ERRORS, MAX_OUTPUT_CHARS, MAX_PROGRAM_CHARS, CodeEnvironment, CodeRun,
                                       CodeSurface, program_entry, program_of, surface_of)

__all__ = ["CodeAgentResult", "CodeEnvironment", "CodeRun", "CodeSurface", "MAX_CODE_ERRORS", "MAX_OUTPUT_CHARS",
           "MAX_PROGRAM_CHARS", "STOPS", "program_entry", "program_of", "run_code_agent", "surface_of"]
