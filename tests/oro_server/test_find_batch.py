"""Several finds over several models at one revision: ``KnowledgeBase.find_each`` and its
prepared twin, and ``model_name``."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from oro_server.clock import FakeClock
from oro_server.exceptions import (
    FilterError,
    InvalidArgument,
    InvalidModelName,
    ParseError,
    QueryTimeout,
    UnknownModel,
)
from oro_server.find_batch import Answers, Find
from oro_server.kb import KnowledgeBase
from oro_server.namespaces import short_name
from oro_server.settings import CoreSettings
from oro_server.types import Term

SCENE = ["ROBOT rdf:type Robot", "PATRICK rdf:type Human", "W_BOX rdf:type Box"]


@pytest.fixture
def clock() -> FakeClock:
    return FakeClock(1000.0)


@pytest.fixture
def kb(clock: FakeClock) -> Iterator[KnowledgeBase]:
    with KnowledgeBase(CoreSettings(data_dir=None, robot_id="ROBOT"), clock=clock) as base:
        base.add([*SCENE, "W_BOX isOn TABLE", "B_BOX isOn TABLE"])
        base.add(["W_BOX isOn SHELF"], models="PATRICK")
        yield base


def names(answers: Answers) -> list[list[dict[str, str]]]:
    return [
        [{k: short_name(v) for k, v in row.items()} for row in rows] for rows in answers.results
    ]


def rows_of(found: list[dict[str, Term]]) -> list[dict[str, str]]:
    return [{k: short_name(v) for k, v in row.items()} for row in found]


def test_each_find_is_answered_in_its_model_at_the_last_revision(kb: KnowledgeBase) -> None:
    answers = kb.find_each(
        [
            Find("PATRICK", ["W_BOX isOn ?y"]),
            Find("ROBOT", ["?x isOn TABLE"], vars=["x"], filters=["?x != :W_BOX"]),
            Find("myself", ["W_BOX isOn ?y"]),
        ]
    )

    assert answers.revision == kb.revision
    assert names(answers) == [[{"y": "SHELF"}], [{"x": "B_BOX"}], [{"y": "TABLE"}]]
    for find, rows in zip(
        [Find("PATRICK", ["W_BOX isOn ?y"]), Find("myself", ["W_BOX isOn ?y"])],
        [answers.results[0], answers.results[2]],
        strict=True,
    ):
        assert rows_of(rows) == rows_of(kb.find(find.patterns, model=find.model))


def test_what_expired_is_retracted_first_and_counted_in_the_revision(
    kb: KnowledgeBase, clock: FakeClock
) -> None:
    kb.add(["CUP isOn TABLE"], lifespan_s=1.0)
    before = kb.revision
    clock.advance(2.0)

    answers = kb.find_each([Find("myself", ["CUP isOn ?y"])])

    assert answers == Answers(before + 1, ([],))


def test_the_budget_is_the_whole_batch_s(kb: KnowledgeBase) -> None:
    finds = [Find("myself", ["?x isOn ?y"]), Find("PATRICK", ["?x isOn ?y"])]

    assert len(kb.find_each(finds, budget_s=60.0).results) == 2
    with pytest.raises(QueryTimeout, match="the batch's in-memory evaluation"):
        kb.find_each(finds, budget_s=1e-9)


def test_the_prepared_batch_reads_when_it_is_called(kb: KnowledgeBase) -> None:
    prepared = kb.prepare_find_each(
        [Find("myself", ["W_BOX isOn ?y"]), Find("PATRICK", ["W_BOX isOn ?y"])]
    )
    kb.revise(add=["W_BOX isOn FLOOR"], remove=["W_BOX isOn *"], models=["myself", "PATRICK"])

    answers = prepared()

    assert answers.revision == kb.revision
    assert names(answers) == [[{"y": "FLOOR"}]] * 2


def test_a_model_gone_before_the_prepared_batch_is_called_is_unknown(kb: KnowledgeBase) -> None:
    prepared = kb.prepare_find_each(
        [Find("myself", ["?x isOn ?y"]), Find("PATRICK", ["?x isOn ?y"])]
    )
    kb.delete_model("PATRICK")

    with pytest.raises(UnknownModel) as gone:
        prepared()
    assert gone.value.detail["field"] == "finds.1.model"


@pytest.mark.parametrize(
    ("bad", "error", "field"),
    [
        (Find("NOBODY", ["?x isOn ?y"]), UnknownModel, "finds.1.model"),
        (Find("PATRICK~PATRICK", ["?x isOn ?y"]), InvalidModelName, "finds.1.model"),
        (Find("myself", ["?x isOn"]), ParseError, "finds.1.patterns"),
        (Find("myself", "?x isOn ?y"), InvalidArgument, "finds.1.patterns"),
        (Find("myself", []), InvalidArgument, "finds.1.patterns"),
        (Find("myself", ["?x isOn ?y"], vars=["z"]), InvalidArgument, "finds.1.vars"),
        (Find("myself", ["?x isOn ?y"], filters=[""]), FilterError, "finds.1.filters"),
    ],
)
def test_a_bad_find_raises_named_at_its_place(
    kb: KnowledgeBase, bad: Find, error: type[Exception], field: str
) -> None:
    with pytest.raises(error) as raised:
        kb.find_each([Find("myself", ["?x isOn ?y"]), bad, Find("NOBODY", ["?x isOn ?y"])])

    detail = raised.value.detail  # type: ignore[attr-defined]
    assert detail["field"] == field
    assert detail["find"] == 1
    assert str(raised.value).startswith(f"{field}: ")
    with pytest.raises(error):
        kb.prepare_find_each([bad], where="body.finds")


def test_the_prefix_names_where_the_finds_came_from(kb: KnowledgeBase) -> None:
    with pytest.raises(UnknownModel, match=r"^body\.finds\.0\.model: no model named 'NOBODY'"):
        kb.find_each([Find("NOBODY", ["?x isOn ?y"])], where="body.finds")


def test_model_name_is_the_model_s_or_the_error_a_read_raises(kb: KnowledgeBase) -> None:
    assert kb.model_name("ROBOT") == "myself"
    assert kb.model_name("PATRICK") == "PATRICK"
    with pytest.raises(UnknownModel):
        kb.model_name("NOBODY")
    with pytest.raises(InvalidModelName, match="twice in a row"):
        kb.model_name("PATRICK~PATRICK")
    with pytest.raises(InvalidModelName):
        kb.model_name("no spaces")
