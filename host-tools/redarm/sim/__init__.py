"""The virtual robot from Python: start the simavr harness, talk to its ptys, read its trace."""
from .process import HARNESS, SimProcess, harness_missing
from .trace import TraceReader

__all__ = ["HARNESS", "SimProcess", "TraceReader", "harness_missing"]
