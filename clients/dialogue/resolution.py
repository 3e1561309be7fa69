"""Which thing the speaker means, in the *speaker's* model: candidates, narrowing, clarification.

"The box": the noun is matched against the classes' labels (``box`` → ``Box``; a noun no class
is labelled with, ``boxes`` included, names nothing); the candidates are that class's instances
in the speaker's model, kept when they have the colour given (``hasColor``). For a "where"
question, among several, the movable objects (``MovableObject``: one asks where a thing is that
can have been moved, not the furniture; "the grey box" still names the big grey one), and
among those the one whose location he knows he does not know
(:attr:`~clients.beliefs.Knowledge.UNKNOWN`): he would not ask where a box is that he believes
he knows the place of. Several left, the properties that tell them apart in his model
(``discriminate``) make the question back: "Which one? The black one or the white one?".

:func:`narrow` is the pure rule; :func:`resolve` and :func:`clarification` read the model.
"""

from __future__ import annotations

import enum
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass

from clients.beliefs import LOCATION_PREDICATES
from clients.dialogue.descriptions import Describer
from clients.dialogue.grammar import Reference
from clients.dialogue.phrases import (
    Placement,
    cannot_tell_apart,
    colored_one,
    placed_one,
    which_one,
)
from clients.knowledge import KnowledgeClient
from contracts.enums import LookupKind

__all__ = ["Outcome", "Resolution", "clarification", "narrow", "noun_classes", "resolve"]


class Outcome(enum.StrEnum):
    """How a reference resolved."""

    #: one thing
    RESOLVED = "resolved"
    #: several things, nothing the speaker believes tells which
    AMBIGUOUS = "ambiguous"
    #: the noun names a class, but the speaker's model has nothing of it (with that colour)
    NO_REFERENT = "no_referent"
    #: the noun names no class
    UNKNOWN_NOUN = "unknown_noun"


@dataclass(frozen=True, slots=True)
class Resolution:
    """What a reference resolved to in the speaker's model."""

    outcome: Outcome
    reference: Reference
    #: the classes the noun names (usually one)
    classes: tuple[str, ...] = ()
    #: the things still meant: one when resolved, several when ambiguous
    candidates: tuple[str, ...] = ()

    @property
    def referent(self) -> str | None:
        """The thing meant, when there is exactly one."""
        return self.candidates[0] if self.outcome is Outcome.RESOLVED else None


def narrow(
    candidates: Sequence[str],
    colors: Mapping[str, Collection[str]],
    color: str | None = None,
    unknown_location: Collection[str] | None = None,
    movable: Collection[str] | None = None,
) -> tuple[str, ...]:
    """The candidates the speaker may mean: those of ``color`` (if given; compared without
    case); then, when several remain, the ``movable`` ones (if given and any is); then, when
    several remain and ``unknown_location`` is given (a "where" question), those among them
    whose location he does not know, if any is."""
    remaining = [
        c
        for c in candidates
        if color is None or color.lower() in {v.lower() for v in colors.get(c, ())}
    ]
    if movable is not None and len(remaining) > 1:
        moving = [c for c in remaining if c in movable]
        if moving:
            remaining = moving
    if unknown_location is not None and len(remaining) > 1:
        unknown = [c for c in remaining if c in unknown_location]
        if unknown:
            remaining = unknown
    return tuple(remaining)


def noun_classes(kb: KnowledgeClient, noun: str) -> tuple[str, ...]:
    """The classes labelled ``noun`` (case aside) in ``kb``'s model, sorted."""
    return tuple(
        sorted(
            str(found.id)
            for found in kb.lookup(noun)
            if found.kind is LookupKind.CLASS
            and found.label is not None
            and found.label.lower() == noun.lower()
        )
    )


def resolve(
    speaker_kb: KnowledgeClient,
    reference: Reference,
    unknown_location: Collection[str] | None = None,
) -> Resolution:
    """Resolve ``reference`` in the speaker's model (``speaker_kb``); ``unknown_location``: the
    objects whose location the speaker does not know, for a "where" question."""
    classes = noun_classes(speaker_kb, reference.noun)
    if not classes:
        return Resolution(Outcome.UNKNOWN_NOUN, reference)
    instances = sorted({str(i) for cls in classes for i in speaker_kb.instances_of(cls)})
    colors: dict[str, set[str]] = {}
    if reference.color is not None:
        for cls in classes:
            for b in speaker_kb.find([f"?x rdf:type {cls}", "?x hasColor ?color"]):
                colors.setdefault(str(b["x"]), set()).add(str(b["color"]))
    movable = None
    if unknown_location is not None:
        movable = {str(i) for i in speaker_kb.instances_of("MovableObject")}
    remaining = narrow(instances, colors, reference.color, unknown_location, movable)
    if not remaining:
        return Resolution(Outcome.NO_REFERENT, reference, classes)
    outcome = Outcome.RESOLVED if len(remaining) == 1 else Outcome.AMBIGUOUS
    return Resolution(outcome, reference, classes, remaining)


def clarification(speaker_kb: KnowledgeClient, resolution: Resolution) -> str:
    """The question back for an ambiguous reference, with what tells the candidates apart in
    the speaker's model: their colour first, else one of their places, else that nothing does."""
    candidates = resolution.candidates
    found = speaker_kb.discriminate(candidates)
    usable = [p for p in ("hasColor", *LOCATION_PREDICATES) if p in found.complete]
    describer = Describer(speaker_kb)
    for prop in usable:
        values = found.values[prop]
        if prop == "hasColor":
            if all(len(values.get(c, ())) == 1 for c in candidates):
                return which_one([colored_one(str(values[c][0])) for c in candidates])
            continue
        options = [
            placed_one(Placement(prop, describer.name(str(v))) for v in values.get(c, ()))
            for c in candidates
            if values.get(c)
        ]
        if len(options) == len(candidates) and len(set(options)) == len(options):
            return which_one(options)
    return cannot_tell_apart(resolution.reference.words)
