"""The grammar: the questions the robot understands, and everything it refuses to guess at."""

from __future__ import annotations

import pytest

from clients.dialogue.grammar import (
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

BOX = Reference("box")


@pytest.mark.parametrize(
    ("utterance", "question"),
    [
        ("Where is the box?", WhereIs(BOX)),
        ("where is the box", WhereIs(BOX)),
        ("WHERE IS THE BOX?", WhereIs(BOX)),
        ("  where   is\tthe  box  ?  ", WhereIs(BOX)),
        ("Where is the white box?", WhereIs(Reference("box", color="white"))),
        ("where is the Pink trashbin", WhereIs(Reference("trashbin", color="pink"))),
        ("where is the movable object?", WhereIs(Reference("movable object"))),
        ("Where is the table?", WhereIs(Reference("table"))),
        # a plural parses: whether the noun names a class is the knowledge base's to say
        ("where is the boxes", WhereIs(Reference("boxes"))),
        # a colour word alone is the noun, not a colour
        ("where is the white?", WhereIs(Reference("white"))),
        ("What is on the table?", WhatIs(Relation.ON, Reference("table"))),
        ("what is in the pink trashbin", WhatIs(Relation.IN, Reference("trashbin", "pink"))),
        ("What is next to the grey box?", WhatIs(Relation.NEXT_TO, Reference("box", "grey"))),
        ("what  is next   to the table ?", WhatIs(Relation.NEXT_TO, Reference("table"))),
        # nested beliefs: the believers in the order said
        ("Where does Patrick think the box is?", WhereThinks(("patrick",), BOX)),
        ("Where does Patrick think Bob thinks the box is?", WhereThinks(("patrick", "bob"), BOX)),
        (
            "where does anne think sally thinks bob thinks the white box is",
            WhereThinks(("anne", "sally", "bob"), Reference("box", "white")),
        ),
        ("where does Patrick think you think the box is", WhereThinks(("patrick", "you"), BOX)),
        ("Does Patrick know where the box is?", DoesKnow(("patrick",), BOX)),
        ("Does Bob think Patrick knows where the box is?", DoesKnow(("bob", "patrick"), BOX)),
        (
            "does bob think patrick thinks anne knows where the black box is",
            DoesKnow(("bob", "patrick", "anne"), Reference("box", "black")),
        ),
    ],
)
def test_questions_in_the_grammar_are_understood(utterance: str, question: Question) -> None:
    assert parse(utterance) == question


@pytest.mark.parametrize(
    "utterance",
    [
        "",
        "   ",
        "?",
        "hello",
        "Where are the boxes?",
        "where is box",
        "where is a box",
        "where is the",
        "where is the box!",
        "where is the box??",
        "where is the box, please?",
        "Where's the box?",
        "where is it",
        "what is the box",
        "what is under the table",
        "what is on",
        "what is next the table",
        "who is on the table",
        "is the box on the table?",
        "where is the b0x",
        "Pick up the box.",
        "where does patrick think is",
        "where does patrick think the box",
        "where does patrick the box is",
        "where does patrick think bob the box is",
        "where does the think the box is",
        "where does patrick think knows thinks the box is",
        "does patrick know the box is",
        "does patrick know where the box",
        "does patrick where the box is",
        "does patrick think knows where the box is",
        "does patrick think bob thinks where the box is",
        "does the know where the box is",
        "does patrick know where is",
    ],
)
def test_anything_else_is_not_understood(utterance: str) -> None:
    result = parse(utterance)
    assert isinstance(result, NotUnderstood)
    assert result.utterance == utterance
    assert result.reason


def test_a_reference_reads_back_as_the_words_used() -> None:
    assert Reference("box", color="white").words == "white box"
    assert Reference("movable object").words == "movable object"


def test_each_relation_has_its_predicate_and_its_words() -> None:
    assert [(r.value, r.words) for r in Relation] == [
        ("isOn", "on"),
        ("isIn", "in"),
        ("isNextTo", "next to"),
    ]
