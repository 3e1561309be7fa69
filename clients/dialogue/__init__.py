"""Dialogue that uses each human's beliefs (section VI-A of the paper).

::

    from clients import KnowledgeClient
    from clients.dialogue import Dialogue, ProactiveHelper

    with KnowledgeClient("http://127.0.0.1:6970") as kb:
        Dialogue(kb).reply("PATRICK", "Where is the box?").text
        # 'It is on the table, next to the pink trashbin.': the box he does not know the place
        # of (resolved in his model), where the robot sees it (answered from its own)
        with ProactiveHelper(kb, ["PATRICK"], say=print):
            ...  # when he looks where he falsely believes the white box is: "The object you are
                 # looking for is next to the pink trashbin."

- :mod:`~clients.dialogue.grammar`: the utterance → a typed question (pure);
- :mod:`~clients.dialogue.phrases`: noun phrases and sentences (pure);
- :mod:`~clients.dialogue.descriptions`: what naming a thing needs, read from a model;
- :mod:`~clients.dialogue.resolution`: what the speaker means, in his model;
- :mod:`~clients.dialogue.nested`: what one believes another believes, from the chain's model;
- :mod:`~clients.dialogue.dialogue`: :class:`Dialogue`, the replies;
- :mod:`~clients.dialogue.proactive`: :class:`ProactiveHelper`, help unasked.
"""

from clients.dialogue.dialogue import NOT_UNDERSTOOD, Dialogue, Reply, ReplyKind, Tell
from clients.dialogue.grammar import (
    COLORS,
    DoesKnow,
    NotUnderstood,
    Question,
    Reference,
    Relation,
    WhatIs,
    WhereIs,
    WhereThinks,
    parse,
)
from clients.dialogue.proactive import ProactiveHelper, Utterance, what_to_tell
from clients.dialogue.resolution import Outcome, Resolution

__all__ = [
    "COLORS",
    "NOT_UNDERSTOOD",
    "Dialogue",
    "DoesKnow",
    "NotUnderstood",
    "Outcome",
    "ProactiveHelper",
    "Question",
    "Reference",
    "Relation",
    "Reply",
    "ReplyKind",
    "Resolution",
    "Tell",
    "Utterance",
    "WhatIs",
    "WhereIs",
    "WhereThinks",
    "parse",
    "what_to_tell",
]
