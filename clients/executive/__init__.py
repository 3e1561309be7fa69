"""Running a shared plan against the server and the body that acts (the geometry worker's
simulation in scenario mode): the streams concurrently, a thread per agent, the causal links
as their synchronisation (:mod:`clients.executive.streams`), each action checked against the
current models (:mod:`clients.executive.checks`), a new plan when the world changed or a step
failed: see :mod:`clients.executive.executive`."""

from clients.executive.executive import Effector, Executive
from clients.executive.outcomes import ExecutionReport, Replan, StepOutcome, StepStatus

__all__ = ["Effector", "ExecutionReport", "Executive", "Replan", "StepOutcome", "StepStatus"]
