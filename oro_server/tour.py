"""``oro tour``: the paper's false-belief story (Fig. 1), played by hand in the knowledge core.

What the geometry worker will push from perception is written here as plain statements, so the
tour shows what the core does with them: one model per agent, inferences, a false belief.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from oro_server.kb import KnowledgeBase
from oro_server.namespaces import python_value
from oro_server.settings import CoreSettings

Say = Callable[[str], None]

_SCENE = [
    "TABLE rdf:type Table",
    "GREY_BOX rdf:type Box",
    "PINK_TRASHBIN rdf:type Trashbin",
    "W_BOX rdf:type Box",
    'W_BOX hasColor "white"',
    "B_BOX rdf:type Box",
    'B_BOX hasColor "black"',
]
_SHARED = [
    "W_BOX isOn TABLE",
    "W_BOX isNextTo GREY_BOX",
    "B_BOX isOn TABLE",
    "B_BOX isNextTo PINK_TRASHBIN",
]
_QUESTIONS = ["W_BOX isNextTo ?where", "B_BOX isNextTo ?where", "?box isAt TABLE"]


def run_tour(data_dir: Path | None, say: Say) -> None:
    with KnowledgeBase(CoreSettings(data_dir=data_dir)) as kb:
        say(f"knowledge base in {data_dir or 'memory'}, models: {', '.join(kb.models())}")
        step(kb, say, "(a) the robot perceives the scene; Patrick and Bob are there", _scene(kb))
        step(
            kb,
            say,
            "(b) Patrick is away; Bob moves both boxes (Patrick's model is not touched)",
            lambda: kb.revise(
                remove=["W_BOX isNextTo *", "B_BOX isNextTo *"],
                add=["W_BOX isNextTo PINK_TRASHBIN", "B_BOX isNextTo GREY_BOX"],
                models=["myself", "BOB"],
            ),
        )
        step(
            kb,
            say,
            "(c) Patrick is back: he sees the black box, not where the white one went",
            lambda: kb.revise(
                remove=["B_BOX isNextTo *"], add=["B_BOX isNextTo GREY_BOX"], models="PATRICK"
            ),
        )
        say("Patrick holds a false belief about W_BOX: his model and the robot's disagree.")
        say(f"history of W_BOX in the robot's model: {len(kb.history(about='W_BOX'))} changes")


def _scene(kb: KnowledgeBase) -> Callable[[], object]:
    def perceive() -> object:
        kb.add([*_SCENE, "PATRICK rdf:type Human", "BOB rdf:type Human"])
        return kb.add([*_SCENE, *_SHARED], models="all")

    return perceive


def step(kb: KnowledgeBase, say: Say, title: str, action: Callable[[], object]) -> None:
    action()
    say("")
    say(title)
    for model in kb.models():
        say(f"  {model}:")
        for question in _QUESTIONS:
            say(f"    {question:<24} -> {_answers(kb, model, question)}")


def _answers(kb: KnowledgeBase, model: str, pattern: str) -> str:
    rows: Sequence[dict[str, object]] = [
        {k: python_value(v) for k, v in row.items()} for row in kb.find([pattern], model=model)
    ]
    values = sorted(str(v) for row in rows for v in row.values())
    return ", ".join(values) or "(nothing)"
