"""A revision's REST answer, built as plain data with remembered statement texts, is what its
schema (``RevisionResult``) encodes, revision after revision."""

from __future__ import annotations

from collections.abc import Callable

import pydantic_core

from api.routes.statements import revision_result, statement_texts
from api.schemas import RevisionResult
from api.settings import ServerSettings
from api.terms import statements
from oro_server.kb import KnowledgeBase
from oro_server.types import Revision


def test_the_answer_is_the_schemas_encoding_and_its_texts_the_statements() -> None:
    with KnowledgeBase(ServerSettings(memory=True).core()) as kb:
        kb.revise(add=["PATRICK rdf:type Human"], models="myself")
        both = ["myself", "PATRICK"]
        edits: tuple[Callable[[], Revision], ...] = (
            lambda: kb.revise(
                add=["a rdf:type Box", "a isOn TABLE", 'a hasColor "w\\"é"'], models=both
            ),
            lambda: kb.revise(update=["a isOn SHELF"], models=both),  # removes a remembered one
            lambda: kb.revise(remove=["a hasColor *"], models=both),
        )
        for edit in edits:
            revision = edit()
            answer = revision_result(revision)
            as_schema = RevisionResult.model_validate(answer)
            assert pydantic_core.to_json(answer) == pydantic_core.to_json(as_schema)
            for change in revision.changes:
                for triples in (change.asserted.added, change.asserted.removed):
                    assert statement_texts(triples) == statements(triples)
            assert answer["changes"]["PATRICK"]["added"] or answer["changes"]["PATRICK"]["removed"]
