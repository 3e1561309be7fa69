"""``oro demo``: a paper scenario end to end, on the embedded default.

One process runs everything the system has, each part through its published interface:

- the knowledge server (the real app on a loopback port, in memory) with the geometry worker
  embedded (``oro serve --scenario``), Algorithm 2 or, with ``beliefs=False``, Algorithm 1;
- the story: the scenario's steps up to the script's ``story_until``, through the worker's
  HTTP endpoints (``/geometry/replay``, then ``/geometry/play`` step by step);
- the dialogue (:mod:`clients.dialogue`): the script's questions, and the proactive help, which
  listens to the events of each human's model all along;
- the planner (:mod:`clients.planner`) over every agent's beliefs read from the server;
- the executive (:mod:`clients.executive`), whose actions, the robot's and the humans', the
  worker simulates (:class:`clients.worker.WorkerClient`), each agent's stream on its own
  thread; a script's scripted moment is played after its step, before the steps that follow it
  in its stream or are linked to it (the executive's ``after_step``); each new plan it makes is
  printed with why. The executive's callbacks are never called at the same time: the log's
  lines do not mix, though two streams' lines may come in another order from run to run.

Output is a readable log, step by step (:mod:`demo.report`), which starts with the link to the
viewer on the demo's server; the dialogue, the plans, the executed steps and the story's steps
also go to the server's activity log (``POST /activity``), which the viewer shows beside the
scene. :func:`run_demo` also returns what happened (:class:`DemoResult`), which the end-to-end
tests check.

Events are asynchronous: so that what the proactive help says shows up next to the step that
caused it, the demo keeps a model of its own, ``demo``, where it ticks once per step; the tick's
event comes on the same events socket as the helper's, after them, and the demo waits for it
(bounded) before it goes on.
"""

from __future__ import annotations

import queue
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from api.app import create_app
from api.background import BackgroundServer
from api.settings import ServerSettings
from clients import MYSELF, KnowledgeClient
from clients.activity import ActivityClient
from clients.beliefs import read_beliefs
from clients.dialogue import Dialogue, ProactiveHelper, Reply, Utterance
from clients.errors import NoPlan
from clients.executive import ExecutionReport, Executive, StepOutcome
from clients.planner import CleanTheTable, PlanStep, SharedPlan, plan, read_task
from clients.types import Event
from clients.worker import WorkerClient
from contracts.facts import parse_fact
from demo.report import Report
from demo.script import DemoScript, DemoScriptError, Question
from geometry.exceptions import InvalidScenario
from geometry.replay import KeyFacts, key_facts
from geometry.scenario.loader import Scenario, Step, load_scenario

__all__ = ["DemoResult", "run_demo"]

#: the demo's own model, where it ticks once per step
TICKS_MODEL = "demo"
#: how long to wait for a tick's event, seconds (it normally comes in a few milliseconds)
TICK_TIMEOUT_S = 5.0


@dataclass(frozen=True, slots=True)
class DemoResult:
    script: DemoScript
    beliefs: bool
    #: per story step: per model, the key facts about the movable objects
    story: tuple[tuple[str, Mapping[str, Mapping[str, KeyFacts]]], ...]
    replies: tuple[tuple[Question, Reply], ...]
    #: what the proactive help said, in order
    utterances: tuple[Utterance, ...]
    #: the first plan (the one beside the script's figure)
    plan: SharedPlan | None
    #: why there is no plan, when there is none
    no_plan: str | None
    #: what the executive did, its new plans included (``report.replans``)
    report: ExecutionReport | None
    #: the models' key facts at the end
    end: Mapping[str, Mapping[str, KeyFacts]] = field(default_factory=dict)


def _bad(script: DemoScript, field: str, reason: str) -> DemoScriptError:
    return DemoScriptError(f"{script.path}: {field}: {reason}", file=str(script.path), field=field)


class _Ticks:
    """A barrier on the events socket: after :meth:`tick` returns, every event of the revisions
    before it has been delivered (and its callback run)."""

    def __init__(self, kb: KnowledgeClient) -> None:
        kb.create_model(TICKS_MODEL)
        self._kb = kb.model(TICKS_MODEL)
        self._seen: queue.Queue[int] = queue.Queue()
        self._count = 0
        self._sub = self._kb.subscribe(["?t demoTick ?n"], self._on_event)

    def _on_event(self, event: Event) -> None:
        for binding in event.bindings:
            self._seen.put(int(binding["n"]))

    def tick(self) -> None:
        self._count += 1
        self._kb.add([f"TICK_{self._count} demoTick {self._count}"])
        try:
            while self._seen.get(timeout=TICK_TIMEOUT_S) < self._count:
                pass
        except queue.Empty:
            pass  # events late: carry on; the log shows them at the next step

    def close(self) -> None:
        self._sub.cancel()


class _Demo:
    def __init__(self, script: DemoScript, out: Callable[[str], None]) -> None:
        self.script = script
        try:
            self.scenario: Scenario = load_scenario(script.scenario)
        except InvalidScenario as error:
            raise _bad(script, "scenario", error.message) from error
        self.steps = self._story_steps()
        self._check_moments()
        self.report = Report(out)
        self.objects = [e.id for e in self.scenario.scene.entities.values() if e.movable]
        self.agents = list(script.agents)
        self.said: queue.Queue[Utterance] = queue.Queue()
        self.utterances: list[Utterance] = []

    # -- the script against its scenario (before anything starts) -----------------------------

    def _names(self) -> list[str]:
        return [step.name for step in self.scenario.steps]

    def _story_steps(self) -> list[Step]:
        """The story's steps the script plays before the robot acts."""
        names = self._names()
        until = self.script.story_until or names[-1]
        if until not in names:
            reason = f"{self.scenario.name} has no step {until!r} (its steps: {', '.join(names)})"
            raise _bad(self.script, "story_until", reason)
        return list(self.scenario.steps[: names.index(until) + 1])

    def _check_moments(self) -> None:
        names = self._names()
        for i, moment in enumerate(self.script.moments):
            if moment.play not in names:
                reason = (
                    f"{self.scenario.name} has no step {moment.play!r} "
                    f"(its steps: {', '.join(names)})"
                )
                raise _bad(self.script, f"moments[{i}].play", reason)

    # -- what the models say -------------------------------------------------------------------

    def models(self, kb: KnowledgeClient) -> dict[str, Mapping[str, KeyFacts]]:
        out: dict[str, Mapping[str, KeyFacts]] = {}
        robot = self.scenario.scene.robot
        existing = set(kb.models())
        for agent in self.agents:
            model = MYSELF if agent == robot else agent
            if model in existing:
                texts = kb.model(model).facts(inferred=False)
                facts = [f for f in map(parse_fact, texts) if f is not None]
                out[model] = key_facts(facts, self.objects)
        return out

    def flush_utterances(self) -> None:
        while True:
            try:
                utterance = self.said.get_nowait()
            except queue.Empty:
                return
            self.utterances.append(utterance)
            self.report.utterance(utterance, self.scenario.scene.robot)

    # -- the parts -----------------------------------------------------------------------------

    def story(
        self, kb: KnowledgeClient, worker: WorkerClient, ticks: _Ticks, steps: list[Step]
    ) -> list[tuple[str, Mapping[str, Mapping[str, KeyFacts]]]]:
        """Show the story step by step (the first one is already played: see :func:`run_demo`)."""
        self.report.section("story")
        seen: list[tuple[str, Mapping[str, Mapping[str, KeyFacts]]]] = []
        for i, step in enumerate(steps):
            if i > 0:
                worker.play(step.name)
            ticks.tick()
            models = self.models(kb)
            self.report.step(step.name, step.description, models)
            self.flush_utterances()
            seen.append((step.name, models))
        return seen

    def dialogue(self, kb: KnowledgeClient) -> list[tuple[Question, Reply]]:
        if not self.script.questions:
            return []
        self.report.section("dialogue")
        dialogue = Dialogue(kb)
        replies = []
        for question in self.script.questions:
            reply = dialogue.reply(question.speaker, question.text)
            self.report.exchange(question.speaker, question.text, self.scenario.scene.robot, reply)
            replies.append((question, reply))
        return replies

    def planning(
        self, kb: KnowledgeClient
    ) -> tuple[SharedPlan | None, CleanTheTable | None, str | None]:
        beside = f", the paper's {self.script.figure}" if self.script.figure else ""
        self.report.section(f"plan: {self.script.goal} ({', '.join(self.agents)}){beside}")
        humans = [a for a in self.agents if a != self.scenario.scene.robot]
        try:
            task = read_task(kb, self.agents)
            shared = plan(read_beliefs(kb, humans=humans), task)
        except NoPlan as error:
            self.report.line(f"no plan: {error.message}")
            return None, None, error.message
        self.report.plan(shared)
        return shared, task, None

    def execution(
        self,
        kb: KnowledgeClient,
        worker: WorkerClient,
        ticks: _Ticks,
        shared: SharedPlan,
        task: CleanTheTable,
    ) -> ExecutionReport:
        self.report.section("execution")
        moments = {m.after: m.play for m in self.script.moments}
        before = self.models(kb)

        def after_step(step: PlanStep, outcome: StepOutcome) -> None:
            nonlocal before
            name = moments.get(str(step.action))
            if name is not None:
                self.report.moment(name, self.scenario.step(name).description)
                worker.play(name)
            ticks.tick()
            self.flush_utterances()
            now = self.models(kb)
            self.report.changes(before, now)
            before = now

        def on_outcome(outcome: StepOutcome) -> None:
            self.report.outcome(outcome)

        executive = Executive(
            kb, worker, on_outcome=on_outcome, after_step=after_step, on_replan=self.report.replan
        )
        result = executive.run(shared, task)
        self.report.line("")
        if result.succeeded:
            again = len(result.replans)
            self.report.line(
                "succeeded"
                + (f", after {again} new plan{'s' if again > 1 else ''}" if again else "")
            )
        else:
            self.report.line(f"did not succeed: {result.gave_up}")
        return result


def run_demo(
    script: DemoScript,
    *,
    beliefs: bool = True,
    out: Callable[[str], None] = print,
    on_served: Callable[[str], None] | None = None,
) -> DemoResult:
    """Run ``script`` end to end; ``beliefs=False``: Algorithm 1 (everyone present is assumed to
    know everything), to see what goes wrong without belief management. The log's first lines
    give the viewer's link (``/viewer/`` on the demo's server); ``on_served(url)`` runs at the
    end, while the server still serves (``oro demo --keep-serving``: until Ctrl-C)."""
    demo = _Demo(script, out)
    # the demo's own server, on a free port: no ORO socket (an `oro serve` may hold 6969)
    settings = ServerSettings(
        memory=True, scenario=script.scenario, geometry_beliefs=beliefs, oro_port=0
    )
    demo.report.title(script, demo.scenario, beliefs)
    with (
        BackgroundServer(create_app(settings)) as server,
        KnowledgeClient(server.url) as kb,
        WorkerClient(f"{server.url}/geometry") as worker,
        ActivityClient(server.url) as activity,
    ):
        after = "" if on_served else "; `oro demo --keep-serving` keeps it up after"
        demo.report.line(f"viewer: {server.url}/viewer/ (while the demo runs{after})")
        demo.report.publish_to(activity.post)
        ticks = _Ticks(kb)
        steps = demo.steps
        # the server's start-up played the whole story: back to its first step, so that the
        # proactive help starts from there (it says what it sees when it starts)
        worker.replay(until=steps[0].name)
        humans = [a for a in demo.scenario.scene.agents if a != demo.scenario.scene.robot]
        with ProactiveHelper(kb, humans, demo.said.put):
            story = demo.story(kb, worker, ticks, steps)
            replies = demo.dialogue(kb)
            shared, task, no_plan = demo.planning(kb)
            report = (
                None
                if shared is None or task is None
                else demo.execution(kb, worker, ticks, shared, task)
            )
            ticks.tick()
            demo.flush_utterances()
        end = demo.models(kb)
        demo.report.section("end")
        demo.report.models(end)
        ticks.close()
        if on_served is not None:
            on_served(server.url)
    return DemoResult(
        script=script,
        beliefs=beliefs,
        story=tuple(story),
        replies=tuple(replies),
        utterances=tuple(demo.utterances),
        plan=shared,
        no_plan=no_plan,
        report=report,
        end=end,
    )
