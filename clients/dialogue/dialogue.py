"""Answering a human's question with what he believes and what the robot knows.

:meth:`Dialogue.reply` parses the utterance (:mod:`~clients.dialogue.grammar`), resolves what it
refers to in the *speaker's* model (:mod:`~clients.dialogue.resolution`: "the box" Patrick asks
the place of is the one he knows he does not know the place of) and answers from the *robot's*
model, in English (:mod:`~clients.dialogue.phrases`); a question about what one believes another
believes ("Where does Patrick think Bob thinks the box is?", "Does Patrick know where the box
is?") from the chain's model (:mod:`~clients.dialogue.nested`)::

    dialogue = Dialogue(kb)
    dialogue.reply("PATRICK", "Where is the box?")
    # Reply(text='It is on the table, next to the pink trashbin.', kind=ReplyKind.ANSWER,
    #       referent='B_BOX', candidates=('B_BOX',))

An answer to "where is ..." tells the speaker where the thing is: given ``tell`` (e.g.
:meth:`clients.worker.WorkerClient.tell`), the dialogue calls it with the speaker and the thing,
so that his beliefs, and those of whoever overheard the answer about his, follow
(:mod:`geometry.announcements`).

An unknown speaker (no ``Human`` of that name in the robot's model) is the caller's mistake, not
a turn of the conversation: :meth:`~Dialogue.reply` raises
:class:`~clients.errors.UnknownAgent` for it rather than answering.
"""

from __future__ import annotations

import enum
from collections.abc import Callable
from dataclasses import dataclass
from typing import Final

from clients.beliefs import LOCATION_PREDICATES, Knowledge, read_beliefs
from clients.dialogue.descriptions import Describer
from clients.dialogue.grammar import DoesKnow, NotUnderstood, WhatIs, WhereIs, WhereThinks, parse
from clients.dialogue.nested import Believers, believers, does_know, where_thinks
from clients.dialogue.phrases import (
    Placement,
    do_not_know_of,
    location_sentence,
    things_sentence,
)
from clients.dialogue.resolution import Outcome, Resolution, clarification, resolve
from clients.errors import UnknownAgent, client_error
from clients.knowledge import MYSELF, KnowledgeClient

__all__ = ["NOT_UNDERSTOOD", "Dialogue", "Reply", "ReplyKind", "Tell", "placements"]

#: what the robot's answer tells: ``tell(agent, obj)``, ``agent`` now believes the robot's
#: position of ``obj`` (:meth:`clients.worker.WorkerClient.tell`)
Tell = Callable[[str, str], object]

#: what the robot says to anything outside its grammar
NOT_UNDERSTOOD: Final = "I did not understand."


class ReplyKind(enum.StrEnum):
    """What kind of reply the robot gives."""

    #: the question is answered
    ANSWER = "answer"
    #: the reference is ambiguous: the robot asks which one
    CLARIFY = "clarify"
    #: outside the grammar, or a noun no class is labelled with
    NOT_UNDERSTOOD = "not_understood"
    #: the speaker's model has nothing the reference could mean
    UNKNOWN_REFERENT = "unknown_referent"
    #: the referent is resolved, but the robot does not know where it is (or, asked what one
    #: believes another believes, what they believe)
    DO_NOT_KNOW = "do_not_know"
    #: a believer the question names is no human the robot knows of
    UNKNOWN_AGENT = "unknown_agent"


@dataclass(frozen=True, slots=True)
class Reply:
    """What the robot answers, and what it understood."""

    text: str
    kind: ReplyKind
    #: the thing the question was resolved to be about, if one
    referent: str | None = None
    #: the things the reference may mean (the referent alone when resolved)
    candidates: tuple[str, ...] = ()


def placements(robot_kb: KnowledgeClient, term: str, describer: Describer) -> list[Placement]:
    """Where ``term`` is in ``robot_kb``'s model (``isIn``, ``isOn``, ``isNextTo``), each
    landmark named by ``describer``, in the order of the predicates then of the landmarks' ids."""
    found: list[Placement] = []
    for predicate in LOCATION_PREDICATES:
        landmarks = sorted(
            {str(b["where"]) for b in robot_kb.find([f"{term} {predicate} ?where"])} - {term}
        )
        found.extend(Placement(predicate, describer.name(landmark)) for landmark in landmarks)
    return found


class Dialogue:
    """Replies to the humans' questions; ``kb``: a client of the server (any view of it);
    ``tell``: called with the speaker and the thing after each answer saying where it is."""

    def __init__(self, kb: KnowledgeClient, tell: Tell | None = None) -> None:
        self._robot = kb.model(MYSELF)
        self._kb = kb
        self._tell = tell

    def _require_human(self, speaker: str) -> None:
        humans = sorted(str(b["h"]) for b in self._robot.find(["?h rdf:type Human"]))
        if speaker not in humans:
            raise client_error(
                UnknownAgent,
                f"{speaker} is not a human the robot knows of, so it cannot tell what he means "
                f"(humans: {', '.join(humans) or 'none'})",
                agent=speaker,
            )

    def reply(self, speaker: str, utterance: str) -> Reply:
        """The robot's reply to ``speaker`` saying ``utterance``.

        Raises :class:`~clients.errors.UnknownAgent` when ``speaker`` is not a ``Human`` of the
        robot's model."""
        self._require_human(speaker)
        question = parse(utterance)
        if isinstance(question, NotUnderstood):
            return Reply(NOT_UNDERSTOOD, ReplyKind.NOT_UNDERSTOOD)
        who: Believers | None = None
        if isinstance(question, WhereThinks | DoesKnow):
            found = believers(self._robot, question.believers)
            if isinstance(found, str):
                return Reply(
                    f"I do not know of anyone called {found.capitalize()}.", ReplyKind.UNKNOWN_AGENT
                )
            who = found
        speaker_kb = self._kb.model(speaker)
        if isinstance(question, WhereIs):
            beliefs = read_beliefs(self._kb, humans=[speaker])
            unknown = {
                o for o in beliefs.objects if beliefs.knowledge(speaker, o) is Knowledge.UNKNOWN
            }
            resolution = resolve(speaker_kb, question.reference, unknown_location=unknown)
        else:
            resolution = resolve(speaker_kb, question.reference)
        failed = self._unresolved(speaker_kb, resolution)
        if failed is not None:
            return failed
        referent = resolution.referent
        assert referent is not None  # resolved: _unresolved answered every other outcome
        describer = Describer(self._robot)
        if isinstance(question, WhereThinks | DoesKnow):
            assert who is not None
            ask = where_thinks if isinstance(question, WhereThinks) else does_know
            answer = ask(self._kb, who, referent, describer)
            kind = ReplyKind.ANSWER if answer.answered else ReplyKind.DO_NOT_KNOW
            return Reply(answer.text, kind, referent, resolution.candidates)
        if isinstance(question, WhereIs):
            where = placements(self._robot, referent, describer)
            kind = ReplyKind.ANSWER if where else ReplyKind.DO_NOT_KNOW
            if where and self._tell is not None:
                self._tell(speaker, referent)
            return Reply(location_sentence(where), kind, referent, resolution.candidates)
        return self._what_is(question, referent, describer, resolution)

    def _unresolved(self, speaker_kb: KnowledgeClient, resolution: Resolution) -> Reply | None:
        """The reply when the reference did not resolve to one thing; ``None`` when it did."""
        match resolution.outcome:
            case Outcome.RESOLVED:
                return None
            case Outcome.UNKNOWN_NOUN:
                return Reply(
                    f'I did not understand "{resolution.reference.noun}".',
                    ReplyKind.NOT_UNDERSTOOD,
                )
            case Outcome.NO_REFERENT:
                return Reply(do_not_know_of(resolution.reference.words), ReplyKind.UNKNOWN_REFERENT)
            case Outcome.AMBIGUOUS:
                return Reply(
                    clarification(speaker_kb, resolution),
                    ReplyKind.CLARIFY,
                    candidates=resolution.candidates,
                )

    def _what_is(
        self, question: WhatIs, landmark: str, describer: Describer, resolution: Resolution
    ) -> Reply:
        predicate = question.relation.value
        things = sorted(
            {str(b["x"]) for b in self._robot.find([f"?x {predicate} {landmark}"])} - {landmark}
        )
        text = things_sentence(
            [describer.name(t) for t in things], predicate, describer.name(landmark)
        )
        return Reply(text, ReplyKind.ANSWER, landmark, resolution.candidates)
