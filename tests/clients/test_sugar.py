"""How the sugar reads its keys (pure: no server): which texts are patterns, how stars are
named and rows keyed, which last item names models, what ``in`` asks."""

from __future__ import annotations

import pytest

from clients._sugar import Ask, Query, contains, model_names, query, rows, terms


def test_terms_keep_quoted_literals_and_iris_whole() -> None:
    assert terms('W_BOX rdfs:label "white box"@en') == ["W_BOX", "rdfs:label", '"white box"@en']
    assert terms("?x isOn <http://a.b/c d>") is None  # no spaces in an IRI
    assert terms("?x  isOn\t<http://a.b/c>") == ["?x", "isOn", "<http://a.b/c>"]
    long = "t1 says '''two words\nand a line'''"
    assert terms(long) == ["t1", "says", "'''two words\nand a line'''"]
    assert terms('x says "unclosed') is None
    assert terms("John's box") is None


def test_a_text_of_three_terms_is_a_find_and_its_stars_are_numbered() -> None:
    assert query("* isOn TABLE") == Query(
        Ask.FIND, patterns=("?__1 isOn TABLE",), variables=("__1",), numbered=True
    )
    assert query("* * *").variables == ("__1", "__2", "__3")
    assert query('?x hasColor "white"') == Query(
        Ask.FIND, patterns=('?x hasColor "white"',), variables=("x",)
    )


def test_named_variables_leave_the_stars_out() -> None:
    found = query(["* isOn ?y", "?y rdf:type Table", "?__pykb isAt ?y"])
    assert found.ask is Ask.FIND
    assert found.patterns == ("?__1 isOn ?y", "?y rdf:type Table", "?__pykb isAt ?y")
    assert (found.variables, found.numbered) == (("y",), False)


def test_without_variables_it_asks_whether_the_patterns_hold() -> None:
    assert query("W_BOX  isOn TABLE") == Query(Ask.HOLDS, patterns=("W_BOX isOn TABLE",))
    assert query(["W_BOX isOn TABLE", "B_BOX isOn TABLE"]).ask is Ask.HOLDS


def test_any_other_text_is_a_lookup_even_in_a_list_of_one() -> None:
    assert query("white box") == Query(Ask.LOOKUP, term="white box")
    assert query(["W_BOX"]) == Query(Ask.LOOKUP, term="W_BOX")
    assert query("the big white box") == Query(Ask.LOOKUP, term="the big white box")


def test_a_last_list_names_the_models() -> None:
    assert query(("?x isOn ?y", ["PATRICK", "default"])).models == ("PATRICK", "default")
    assert query(["white box", ["PATRICK"]]) == Query(
        Ask.LOOKUP, term="white box", models=("PATRICK",)
    )
    assert query(["?x isOn ?y", "?y isIn ?z"]).models is None  # a text last is a pattern


def test_model_names_resolve_default_and_all() -> None:
    assert model_names(query("?x a b"), "PATRICK", None) == ["PATRICK"]
    assert model_names(query(("?x a b", [])), "PATRICK", None) == ["PATRICK"]
    named = query(("?x a b", ["default", "BOB", "myself"]))
    assert model_names(named, "PATRICK", None) == ["myself", "BOB"]
    every = query(("?x a b", ["all"]))
    assert model_names(every, "myself", ["myself", "BOB"]) == ["myself", "BOB"]


def test_bad_keys_are_refused_by_name() -> None:
    with pytest.raises(ValueError, match="needs a pattern"):
        query([])
    with pytest.raises(TypeError, match="patterns must be strings"):
        query(["?x isOn ?y", 42, ["m"]])  # type: ignore[list-item]


def test_rows_of_stars_are_keyed_var1_var2() -> None:
    stars = query("* * TABLE")
    assert rows(stars, [{"__1": "W_BOX", "__2": "isOn"}]) == [{"var1": "W_BOX", "var2": "isOn"}]
    named = query("?x isOn *")
    assert rows(named, [{"x": "W_BOX"}]) == [{"x": "W_BOX"}]


def test_in_asks_whether_a_statement_holds_or_a_name_is_known() -> None:
    assert contains("W_BOX isOn TABLE") == Query(Ask.HOLDS, patterns=("W_BOX isOn TABLE",))
    assert contains("white box") == Query(Ask.LOOKUP, term="white box")
    assert contains(["W_BOX isOn TABLE", "B_BOX isOn TABLE"]) == Query(
        Ask.HOLDS, patterns=("W_BOX isOn TABLE", "B_BOX isOn TABLE")
    )
    assert contains(42) is None
    assert contains([]) is None
    assert contains([1, 2]) is None
