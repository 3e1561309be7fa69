"""The robot's English: noun phrases and sentences, from facts given to it. Pure.

A thing is named by :class:`Description` (what a model says of it: its ``rdfs:label``, its
``hasColor``, its class's label): ``the`` + its label if it has one, else ``the`` + its colour +
its class's label (``the pink trashbin``, ``the table``), else its id.

A location is a sequence of :class:`Placement` (a predicate and the landmark's noun phrase); a
sentence says them in the order ``isIn``, ``isOn``, ``isNextTo``, the landmarks of one predicate
joined with "and"::

    location_sentence([Placement("isOn", "the table"), Placement("isNextTo", "the pink trashbin")])
    # 'It is on the table, next to the pink trashbin.'
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Final

from clients.beliefs import LOCATION_PREDICATES

__all__ = [
    "Description",
    "Placement",
    "believed_sentence",
    "cannot_tell_apart",
    "capitalized",
    "colored_one",
    "do_not_know_of",
    "do_not_know_what",
    "do_not_know_whether",
    "join",
    "knows_sentence",
    "location_phrase",
    "location_sentence",
    "looking_for_sentence",
    "not_known_sentence",
    "noun_phrase",
    "placed_one",
    "things_sentence",
    "thinks",
    "which_one",
]

#: each location predicate in English
PREDICATE_WORDS: Final = {"isIn": "in", "isOn": "on", "isNextTo": "next to"}

#: what the robot says when it does not know where the thing asked about is
DO_NOT_KNOW_WHERE: Final = "I do not know where it is."


@dataclass(frozen=True, slots=True)
class Description:
    """What a model says of a thing, for naming it."""

    #: its id (``PINK_TRASHBIN``), the last resort
    term: str
    #: its ``rdfs:label``, if it has one
    label: str | None = None
    #: its ``hasColor``, if it has one
    color: str | None = None
    #: the label of its most specific class, if it has one
    class_label: str | None = None


@dataclass(frozen=True, slots=True)
class Placement:
    """One part of a location: ``isNextTo`` the landmark named ``the pink trashbin``."""

    predicate: str
    landmark: str


def noun_phrase(thing: Description) -> str:
    """``the white box``, ``the table``, ``the`` + its label; its id when nothing names it."""
    if thing.label:
        return f"the {thing.label}"
    if thing.class_label:
        adjective = f"{thing.color} " if thing.color else ""
        return f"the {adjective}{thing.class_label}"
    return thing.term


def capitalized(text: str) -> str:
    """The text with its first letter upper case (the rest untouched: labels keep theirs)."""
    return text[:1].upper() + text[1:]


def join(items: Sequence[str], last: str = "and") -> str:
    """``a``, ``a and b``, ``a, b and c`` (or with ``last="or"``)."""
    if not items:
        raise ValueError("nothing to join")
    if len(items) == 1:
        return items[0]
    return f"{', '.join(items[:-1])} {last} {items[-1]}"


def _ordered(placements: Iterable[Placement]) -> list[tuple[str, list[str]]]:
    by_predicate: dict[str, list[str]] = {}
    for placement in placements:
        if placement.predicate not in PREDICATE_WORDS:
            raise ValueError(
                f"{placement.predicate} is not a location predicate "
                f"({', '.join(LOCATION_PREDICATES)})"
            )
        landmarks = by_predicate.setdefault(placement.predicate, [])
        if placement.landmark not in landmarks:
            landmarks.append(placement.landmark)
    return [(p, by_predicate[p]) for p in LOCATION_PREDICATES if p in by_predicate]


def location_phrase(placements: Iterable[Placement]) -> str:
    """``on the table, next to the pink trashbin``; empty when there is no placement."""
    return ", ".join(
        f"{PREDICATE_WORDS[predicate]} {join(landmarks)}"
        for predicate, landmarks in _ordered(placements)
    )


def location_sentence(placements: Iterable[Placement]) -> str:
    """``It is on the table, next to the pink trashbin.``, or that the robot does not know."""
    phrase = location_phrase(placements)
    return f"It is {phrase}." if phrase else DO_NOT_KNOW_WHERE


def looking_for_sentence(placements: Iterable[Placement]) -> str:
    """``The object you are looking for is next to the pink trashbin.``"""
    phrase = location_phrase(placements)
    if not phrase:
        raise ValueError("nothing to say of where the object is")
    return f"The object you are looking for is {phrase}."


def things_sentence(things: Sequence[str], predicate: str, landmark: str) -> str:
    """``The white box and the black box are on the table.`` / ``Nothing is on the table.``"""
    where = f"{PREDICATE_WORDS[predicate]} {landmark}"
    if not things:
        return f"Nothing is {where}."
    verb = "is" if len(things) == 1 else "are"
    return f"{capitalized(join(things))} {verb} {where}."


def which_one(options: Sequence[str]) -> str:
    """``Which one? The black one or the white one?`` (options: ``the black one``, ...)."""
    return f"Which one? {capitalized(join(options, 'or'))}?"


def colored_one(color: str) -> str:
    """``the black one``: a candidate told apart by its colour."""
    return f"the {color} one"


def placed_one(placements: Iterable[Placement]) -> str:
    """``the one next to the grey box``: a candidate told apart by where it is."""
    phrase = location_phrase(placements)
    if not phrase:
        raise ValueError("a candidate told apart by its place needs a placement")
    return f"the one {phrase}"


def cannot_tell_apart(words: str) -> str:
    """When nothing the speaker knows tells the candidates apart."""
    return f"Which {words} do you mean? I cannot tell them apart."


def do_not_know_of(words: str) -> str:
    """``I do not know of any box.`` / ``I do not know of any white box.``"""
    return f"I do not know of any {words}."


# -- what one believes another believes: the believers named, "I" the robot ----------------------

#: the robot's name for itself among believers
ROBOT_SELF: Final = "I"


def _verb(name: str, verb: str) -> str:
    return f"{name} {verb}" if name == ROBOT_SELF else f"{name} {verb}s"


def thinks(believers: Sequence[str]) -> str:
    """``Patrick thinks Bob thinks`` (``I think`` for the robot); empty for no believer."""
    return " ".join(_verb(name, "think") for name in believers)


def _clause(believers: Sequence[str], text: str) -> str:
    head = thinks(believers)
    return f"{head} {text}" if head else text


def believed_sentence(
    believers: Sequence[str], placements: Iterable[Placement], answer: str = ""
) -> str:
    """``Patrick thinks Bob thinks it is on the table, next to the pink trashbin.``, after
    ``answer`` (``No``) if one."""
    phrase = location_phrase(placements)
    if not phrase:
        raise ValueError("nothing to say of where they think it is")
    text = _clause(believers, f"it is {phrase}.")
    return f"{answer}, {text}" if answer else capitalized(text)


def not_known_sentence(believers: Sequence[str], answer: str = "") -> str:
    """``Patrick thinks Bob does not know where it is.`` (the last believer does not know; the
    others think so), after ``answer`` (``No``) if one."""
    *others, last = believers
    does = "do" if last == ROBOT_SELF else "does"
    text = _clause(others, f"{last} {does} not know where it is.")
    return f"{answer}, {text}" if answer else capitalized(text)


def knows_sentence(believers: Sequence[str]) -> str:
    """``Yes, Patrick thinks Bob knows where it is.`` (the last believer knows; the others
    think so)."""
    *others, last = believers
    knows = _verb(last, "know")
    return f"Yes, {_clause(others, f'{knows} where it is.')}"


def do_not_know_whether(believers: Sequence[str]) -> str:
    """``I do not know whether Patrick thinks Bob knows where it is.``"""
    *others, last = believers
    return f"I do not know whether {_clause(others, _verb(last, 'know'))} where it is."


def do_not_know_what(believers: Sequence[str]) -> str:
    """``I do not know where Patrick thinks Bob thinks it is.``"""
    return f"I do not know where {thinks(believers)} it is."
