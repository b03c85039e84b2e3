"""alpha-trace: the Agent Alpha search, its event stream, LLM and environment protocols."""

__version__ = "0.1.0"
