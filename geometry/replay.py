"""Replaying a scenario: every frame of its story through a :class:`~geometry.worker.Worker`,
into a sink, step by step.

::

    from clients import KnowledgeClient
    from geometry.replay import replay
    from geometry.scenario.loader import paper_scenario
    from worker.http_sink import ClientSink

    with KnowledgeClient("http://127.0.0.1:6970") as kb:
        worker = replay(paper_scenario("paper-fig1"), ClientSink(kb))
        kb.model("PATRICK").check(["W_BOX isNextTo GREY_BOX"])    # True: his false belief

``on_step`` is called after the last frame of each step, when every push of the step has been
acknowledged by the sink (a :class:`~worker.http_sink.ClientSink` returns once the server has the
revision): that is where a test checks the models, or the command line prints them.

:func:`key_facts` is the short, readable summary of one model the command line prints: what it
says about the movable objects (where they are, who sees them, who looks at them, what is not
known), each statement turned so that the object is its subject.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

from contracts.facts import ModelFact, Predicate, is_fact
from geometry.beliefs import Algorithm
from geometry.scenario.loader import Scenario, Step
from geometry.settings import GeometrySettings
from geometry.sinks import FactSink
from geometry.worker import Worker, within_the_robots_area

__all__ = ["KEY_PREDICATES", "KeyFacts", "key_facts", "replay", "summary"]


def replay(
    scenario: Scenario,
    sink: FactSink,
    *,
    algorithm: Algorithm = Algorithm.DISTINCT_BELIEFS,
    on_step: Callable[[Step, Worker], None] | None = None,
    settings: GeometrySettings | None = None,
    take_over: bool = False,
) -> Worker:
    """Feed every frame of ``scenario`` to a new worker pushing into ``sink``; call
    ``on_step(step, worker)`` after each step. Returns the worker, at the story's end.
    ``take_over``: the worker starts from what the sink's models hold
    (:meth:`Worker.take_over`: the first frame removes what an earlier run left that no
    longer holds).

    Errors propagate as they come: a sink that fails (the server is unreachable) stops the
    replay at that frame, the worker as it was before it."""
    worker = Worker(scenario.scene, sink, settings=settings, algorithm=algorithm)
    if take_over:
        worker.take_over()
    for step in scenario.steps:
        for frame in step.frames:
            worker.process(frame)
        if on_step is not None:
            on_step(step, worker)
    return worker


#: how :func:`key_facts` shows ``A looksAt X``: ``X isLookedAtBy A``
LOOKED_AT_BY = "isLookedAtBy"

#: the predicates :func:`key_facts` keeps, in the order it shows them
KEY_PREDICATES: tuple[str, ...] = (
    Predicate.HAS_KNOWN_LOCATION,
    Predicate.IS_ON,
    Predicate.IS_IN,
    Predicate.IS_NEXT_TO,
    Predicate.IS_VISIBLE_BY,
    LOOKED_AT_BY,
)

#: the predicates whose facts hold both ways (``GREY_BOX isNextTo W_BOX`` is shown as
#: ``W_BOX isNextTo GREY_BOX``)
_SYMMETRIC = frozenset({Predicate.IS_NEXT_TO})

#: one object's key facts: (predicate, its values sorted), in :data:`KEY_PREDICATES`' order
KeyFacts = tuple[tuple[str, tuple[str, ...]], ...]


def key_facts(facts: Iterable[ModelFact], objects: Iterable[str]) -> dict[str, KeyFacts]:
    """For each of ``objects`` (in the order given): what ``facts`` say of it with the
    predicates of :data:`KEY_PREDICATES`.

    ``A looksAt X`` is shown as ``X isLookedAtBy A``; a symmetric statement whose object is one
    of ``objects`` is turned round. An object the facts say nothing about gets ``()``; the
    scene's statements are not looked at."""
    wanted = list(dict.fromkeys(objects))
    found: dict[str, dict[str, set[str]]] = {obj: {} for obj in wanted}

    def keep(subject: str, predicate: str, value: str) -> None:
        if subject in found and predicate in KEY_PREDICATES:
            found[subject].setdefault(predicate, set()).add(value)

    for fact in facts:
        if not is_fact(fact):
            continue
        subject, predicate, value = fact
        if predicate is Predicate.LOOKS_AT:
            keep(value, LOOKED_AT_BY, subject)
            continue
        keep(subject, predicate, value)
        if predicate in _SYMMETRIC:
            keep(value, predicate, subject)
    return {
        obj: tuple(
            (predicate, tuple(sorted(found[obj][predicate])))
            for predicate in KEY_PREDICATES
            if predicate in found[obj]
        )
        for obj in wanted
    }


def _render(facts: KeyFacts) -> str:
    if not facts:
        return "(nothing)"
    return "; ".join(f"{predicate} {', '.join(values)}" for predicate, values in facts)


def summary(worker: Worker) -> list[str]:
    """A few readable lines: each model's key facts about the movable objects, as last pushed.

    The robot's model (``myself``) first, then each other agent's in the scene's order; a model
    whose key facts are the robot's is shown as ``same as myself``; an agent away (or in another
    area than the robot's) is marked: his model is not updated while he is away, it holds what
    he believed when he left."""
    scene = worker.scene
    objects = [eid for eid, entity in scene.entities.items() if entity.movable]
    agents = [scene.robot, *(a for a in scene.agents if a != scene.robot)]
    width = max(len(worker.model_of(a)) for a in agents) + 2
    # an agent in another area than the robot's is away too
    world = None if worker.world is None else within_the_robots_area(worker.world, scene)
    robot_facts: dict[str, KeyFacts] | None = None
    lines: list[str] = []
    for agent in agents:
        model = worker.model_of(agent)
        label = model.ljust(width)
        state = None if world is None else world.agents.get(agent)
        away = state is not None and not state.present
        facts = worker.facts.get(model)
        if facts is None:
            lines.append(f"{label}(no model yet: {agent} has not been present)")
            continue
        described = key_facts(facts, objects)
        if agent == scene.robot:
            robot_facts = described
        elif described == robot_facts and not away:
            lines.append(f"{label}same as myself")
            continue
        tag = f"(away: the model as it was when {agent} left)" if away else ""
        width_obj = max(len(obj) for obj in objects) + 2 if objects else 0
        if tag:
            lines.append(f"{label}{tag}")
            label = " " * width
        for obj in objects:
            lines.append(f"{label}{obj.ljust(width_obj)}{_render(described[obj])}")
            label = " " * width
    return lines
