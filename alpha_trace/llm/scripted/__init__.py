"""The scripted model (see skill.py for its frozen noise model)."""

from alpha_trace.llm.scripted.model import ScriptedModel
from alpha_trace.llm.scripted.skill import NOISE_MODEL_VERSION, Skill

__all__ = ["ScriptedModel", "Skill", "NOISE_MODEL_VERSION"]
