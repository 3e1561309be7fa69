"""Running a shared plan against the server and the body that acts (the geometry worker's
simulation in scenario mode), monitoring the humans' beliefs as it goes: see
:mod:`clients.executive.executive`."""

from clients.executive.executive import Effector, Executive
from clients.executive.outcomes import ExecutionReport, StepOutcome, StepStatus

__all__ = ["Effector", "ExecutionReport", "Executive", "StepOutcome", "StepStatus"]
