"""A user query is measured before it reaches the store: its size, depth, tokens and patterns.

(The form and ``SERVICE`` scans are tested against pyoxigraph's parser in
``tests/api/test_sparql.py``.)"""

from __future__ import annotations

import pytest
from pyoxigraph import NamedNode

from oro_server.grammar import parse_patterns
from oro_server.kb import KnowledgeBase
from oro_server.queries import build_query
from oro_server.settings import CoreSettings, QueryLimits
from oro_server.sparql import Dataset, QueryTooLarge, UnknownGraph, check_query, measure

LIMITS = QueryLimits()


def deep(n: int) -> str:
    return "SELECT * WHERE {" + "{" * n + "}" * n + "}"


def patterns(n: int) -> str:
    return "SELECT * WHERE {" + " ".join(f"?s{i} ?p ?o{i} ." for i in range(n)) + "}"


def refused(query: str, limits: QueryLimits = LIMITS) -> dict[str, object]:
    with pytest.raises(QueryTooLarge) as caught:
        check_query(query, limits)
    return dict(caught.value.detail)


class TestMeasure:
    def test_an_ordinary_query_is_measured_as_written(self) -> None:
        shape = measure("SELECT ?x WHERE { ?x <http://e/p> ?y . ?y ?q 'a.b' FILTER(?y < 3) }")

        assert shape.depth == 2  # the group, the filter's parentheses
        assert shape.triple_patterns == 2  # one group, one separator
        assert shape.service is None
        assert shape.complete

    def test_strings_iris_and_comments_hold_no_brackets(self) -> None:
        shape = measure('ASK { ?s ?p "{{{((" . ?s ?p <http://e/{> } # }}}{{{')

        assert shape.depth == 1

    def test_service_is_found_where_it_is(self) -> None:
        query = "SELECT * { SERVICE <http://e/> { ?s ?p ?o } }"

        assert measure(query).service == query.index("SERVICE")


class TestSparqlLimits:
    def test_a_query_5000_groups_deep_is_refused_naming_the_depth_limit(self) -> None:
        detail = refused(deep(5000))

        assert detail["limit"] == "sparql_max_depth"
        assert detail["maximum"] == LIMITS.sparql_max_depth
        assert isinstance(detail["measured"], int)
        assert detail["measured"] > LIMITS.sparql_max_depth

    def test_a_query_as_deep_as_the_limit_passes(self) -> None:
        check_query(deep(LIMITS.sparql_max_depth - 1))

    def test_parentheses_count_towards_the_depth(self) -> None:
        detail = refused("ASK { FILTER(" + "(" * 200 + "1" + ")" * 200 + ") }")

        assert detail["limit"] == "sparql_max_depth"
        assert detail["measured"] == 202

    def test_a_query_past_the_length_is_refused_before_it_is_scanned(self) -> None:
        query = "ASK { ?s ?p ?o }" + " " * LIMITS.sparql_max_chars

        detail = refused(query)

        assert detail == {
            "limit": "sparql_max_chars",
            "maximum": LIMITS.sparql_max_chars,
            "measured": len(query),
            "unit": "characters",
        }

    def test_a_long_chain_of_operators_is_refused_naming_the_token_limit(self) -> None:
        detail = refused("ASK { FILTER(" + "!" * 20_000 + "true) }")

        assert detail["limit"] == "sparql_max_tokens"

    def test_too_many_triple_patterns_are_refused(self) -> None:
        detail = refused(patterns(300))

        assert detail["limit"] == "sparql_max_triple_patterns"
        assert detail["measured"] == 301  # 300 separators and the group

    def test_the_limits_are_settings(self) -> None:
        strict = QueryLimits(sparql_max_depth=3)

        check_query(deep(2), strict)
        assert refused(deep(3), strict)["limit"] == "sparql_max_depth"

    def test_the_message_names_the_limit_and_the_measured_value(self) -> None:
        with pytest.raises(QueryTooLarge) as caught:
            check_query(patterns(300))

        assert "sparql_max_triple_patterns" in caught.value.message
        assert "301 triple patterns" in caught.value.message


class TestFindLimits:
    def test_too_many_patterns_are_refused_naming_the_field(self) -> None:
        many = parse_patterns([f"?x p{i} ?y" for i in range(LIMITS.find_max_patterns + 1)])

        with pytest.raises(QueryTooLarge) as caught:
            build_query(many, None, ())

        assert caught.value.detail["limit"] == "find_max_patterns"
        assert caught.value.detail["field"] == "patterns"

    def test_too_many_filters_are_refused(self) -> None:
        with pytest.raises(QueryTooLarge) as caught:
            build_query(parse_patterns(["?x p ?y"]), None, ["?y > 1"] * 33)

        assert caught.value.detail["limit"] == "find_max_filters"

    def test_a_deeply_nested_filter_is_refused_naming_it(self) -> None:
        nested = "(" * 500 + "?y > 1" + ")" * 500

        with pytest.raises(QueryTooLarge) as caught:
            build_query(parse_patterns(["?x p ?y"]), None, ["?y > 0", nested])

        assert caught.value.detail["limit"] == "sparql_max_depth"
        assert caught.value.detail["index"] == 1

    def test_the_knowledge_base_applies_its_own_limits(self) -> None:
        settings = CoreSettings(query_limits=QueryLimits(find_max_patterns=1))
        with KnowledgeBase(settings) as kb:
            kb.add(["a p b"])

            assert len(kb.find(["?x p ?y"])) == 1
            with pytest.raises(QueryTooLarge):
                kb.find(["?x p ?y", "?y p ?z"])
            with pytest.raises(QueryTooLarge):
                kb.sparql(deep(200))


# --- the dataset and the base ---------------------------------------------------------------


def test_a_dataset_chooses_among_the_models_graphs(kb: KnowledgeBase) -> None:
    kb.add(["W_BOX rdf:type Box", "W_BOX isOn TABLE"])
    query = "SELECT ?p WHERE { oro:W_BOX ?p oro:TABLE }"

    def predicates(dataset: Dataset | None) -> set[str]:
        rows = kb.sparql(query, dataset=dataset).rows
        return {row["p"].value.rsplit("#", 1)[-1] for row in rows}

    assert {"isOn", "isAt"} <= predicates(None)
    assert predicates(Dataset(default_graphs=("urn:oro:model/myself",))) == {"isOn"}
    inferred = predicates(Dataset(default_graphs=("urn:oro:model/myself/inferred",)))
    assert "isAt" in inferred and "isOn" not in inferred
    assert predicates(Dataset(named_graphs=("urn:oro:model/myself",))) == set()
    with pytest.raises(UnknownGraph, match="urn:oro:meta"):
        kb.sparql(query, dataset=Dataset(default_graphs=("urn:oro:meta",)))
    constructed = kb.sparql("CONSTRUCT { <s> <p> <o> } WHERE {}", base_iri="http://h/m/q")
    assert constructed.triples == [
        (NamedNode("http://h/m/s"), NamedNode("http://h/m/p"), NamedNode("http://h/m/o"))
    ]
