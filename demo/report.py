"""The demo's log: what it prints, step by step, in plain text.

Each model's key facts are :func:`geometry.replay.key_facts` (where each movable object is, who
sees it, who looks at it, what is not known); a human's model that says the same as the robot's
is shown as ``same as myself``, so the distinct beliefs stand out.
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable, Mapping

from clients import MYSELF
from clients.activity import ActivityEntry
from clients.dialogue import Reply, Utterance
from clients.executive import Replan, StepOutcome
from clients.planner import SharedPlan
from demo.script import DemoScript
from geometry.replay import KeyFacts
from geometry.scenario.loader import Scenario

__all__ = ["Report"]

Models = Mapping[str, Mapping[str, KeyFacts]]

_INDENT = "    "


def _facts(facts: KeyFacts) -> str:
    if not facts:
        return "(nothing)"
    return "; ".join(f"{predicate} {', '.join(values)}" for predicate, values in facts)


class Report:
    """The log, printed by ``out``; with :meth:`publish_to`, its dialogue, plans, steps and
    story also go to the server's activity log (``POST /activity``), where a viewer shows
    them."""

    def __init__(self, out: Callable[[str], None]) -> None:
        self._out = out
        self._publish: Callable[[ActivityEntry], object] | None = None

    def publish_to(self, publish: Callable[[ActivityEntry], object]) -> None:
        self._publish = publish

    def line(self, text: str) -> None:
        self._out(text)

    def entry(self, kind: str, text: str, who: str | None = None, to: str | None = None) -> None:
        if self._publish is not None:
            self._publish(ActivityEntry(kind, text, who=who, to=to))

    def title(self, script: DemoScript, scenario: Scenario, beliefs: bool) -> None:
        algorithm = (
            "Algorithm 2: each human's own beliefs"
            if beliefs
            else "Algorithm 1 (--no-beliefs): every present human is assumed to know everything"
        )
        self.line(f"oro demo {script.name}: scenario {scenario.name}, {algorithm}")
        if scenario.description:
            for text in textwrap.wrap(scenario.description, 96):
                self.line(f"  {text}")

    def section(self, name: str) -> None:
        self.line("")
        self.line(f"== {name} ==")

    def models(self, models: Models) -> None:
        robot = models.get(MYSELF)
        width = max((len(m) for m in models), default=0) + 2
        for model, per_object in models.items():
            label = model.ljust(width)
            if model != MYSELF and per_object == robot:
                self.line(f"{_INDENT}{label}same as myself")
                continue
            obj_width = max((len(o) for o in per_object), default=0) + 2
            for obj, facts in per_object.items():
                self.line(f"{_INDENT}{label}{obj.ljust(obj_width)}{_facts(facts)}")
                label = " " * width

    def step(self, name: str, description: str, models: Models) -> None:
        self.entry("story", f"{name}: {' '.join(description.split())}")
        self.line(f"-- {name}")
        for text in textwrap.wrap(description, 92):
            self.line(f"   {text}")
        self.models(models)

    def utterance(self, said: Utterance, robot: str) -> None:
        self.entry("said", said.text, who=robot, to=said.to)
        self.line(f"{_INDENT}{robot} (to {said.to}, unasked): {said.text}")

    def exchange(self, speaker: str, text: str, robot: str, reply: Reply) -> None:
        self.entry("said", text, who=speaker, to=robot)
        self.entry("said", reply.text, who=robot, to=speaker)
        self.line(f"{_INDENT}{speaker}: {text}")
        self.line(f"{_INDENT}{robot}: {reply.text}")

    def plan(self, shared: SharedPlan) -> None:
        self.entry("plan", shared.render())
        for text in shared.render().splitlines():
            self.line(f"{_INDENT}{text}")

    def replan(self, replan: Replan) -> None:
        """A new plan, and why."""
        self.entry("plan", f"new plan: {replan.reason}\n{replan.plan.render()}")
        self.line(f"{_INDENT}new plan: {replan.reason}")
        for text in replan.plan.render().splitlines():
            self.line(f"{_INDENT}  {text}")

    def moment(self, name: str, description: str) -> None:
        self.entry("story", f"{name}: {' '.join(description.split())}")
        self.line(f"{_INDENT}(meanwhile, the scenario's step {name}: {description.strip()})")

    def outcome(self, outcome: StepOutcome) -> None:
        self.entry("step", str(outcome).strip(), who=outcome.action.agent)
        self.line(f"{_INDENT}{outcome}")

    def changes(self, before: Models, after: Models) -> None:
        """The key facts that changed, per model and object."""
        for model, per_object in after.items():
            for obj, facts in per_object.items():
                old = before.get(model, {}).get(obj)
                if old != facts:
                    self.line(f"{_INDENT}      {model}: {obj} {_facts(facts)}")
