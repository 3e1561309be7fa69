"""ORO's short statement syntax: every term form, every error and its column, SPARQL round trips."""

from __future__ import annotations

import pytest
from hypothesis import given
from hypothesis import strategies as st
from pyoxigraph import BlankNode, Literal, NamedNode, Store, Variable

from contracts.errors import BadRequest
from oro_server.exceptions import (
    IllTypedLiteral,
    InvalidArgument,
    InvalidStatement,
    ParseError,
    UnknownPrefix,
)
from oro_server.grammar import (
    is_generated_variable,
    parse_pattern,
    parse_patterns,
    parse_statement,
    parse_statements,
    parse_term,
    pattern_variables,
    to_sparql_term,
)
from oro_server.literals import canonical_literal
from oro_server.namespaces import DEFAULT_PREFIXES, ORO, RDF, RDFS, XSD
from oro_server.types import PatternTerm, Term

EX = "http://example.org/"


def oro(name: str) -> NamedNode:
    return NamedNode(ORO + name)


def xsd(name: str) -> NamedNode:
    return NamedNode(XSD + name)


def parse_error(text: str) -> ParseError:
    with pytest.raises(ParseError) as info:
        parse_statement(text)
    return info.value


# --- names ---------------------------------------------------------------------------------------


def test_bare_name_is_in_the_default_namespace() -> None:
    assert parse_statement("W_BOX isOn TABLE") == (oro("W_BOX"), oro("isOn"), oro("TABLE"))


def test_names_may_hold_digits_dashes_dots_and_unicode_letters() -> None:
    s, p, o = parse_statement("box-2.small été 3D_MODEL")
    assert s == oro("box-2.small")
    assert p == oro("été")
    assert o == oro("3D_MODEL")


def test_a_dot_inside_a_name_is_part_of_it_but_a_final_dot_ends_the_statement() -> None:
    assert parse_statement("a.b p c.d.") == (oro("a.b"), oro("p"), oro("c.d"))


def test_prefixed_names_expand_with_the_default_prefixes() -> None:
    assert parse_statement("oro:Box rdfs:subClassOf owl:Thing") == (
        oro("Box"),
        NamedNode(RDFS + "subClassOf"),
        NamedNode("http://www.w3.org/2002/07/owl#Thing"),
    )


def test_empty_prefix_is_the_default_namespace() -> None:
    assert parse_statement(":Box :p :") == (oro("Box"), oro("p"), NamedNode(ORO))


def test_a_prefix_alone_names_its_namespace() -> None:
    assert parse_statement("x p rdf:")[2] == NamedNode(RDF)


def test_custom_prefixes_are_used_instead_of_the_defaults() -> None:
    prefixes = {"ex": EX, "": EX + "default#"}
    assert parse_statement("ex:a b ex:c", prefixes) == (
        NamedNode(EX + "a"),
        NamedNode(EX + "default#b"),
        NamedNode(EX + "c"),
    )


def test_a_changed_prefix_map_is_not_served_from_the_cache() -> None:
    prefixes = {"ex": EX}
    first = parse_statement("ex:a ex:b ex:c", prefixes)
    prefixes["ex"] = EX + "other/"
    second = parse_statement("ex:a ex:b ex:c", prefixes)
    assert first[0] == NamedNode(EX + "a")
    assert second[0] == NamedNode(EX + "other/a")


def test_full_iri() -> None:
    assert parse_statement(f"<{EX}x> <{EX}p> <{EX}y>") == (
        NamedNode(EX + "x"),
        NamedNode(EX + "p"),
        NamedNode(EX + "y"),
    )


def test_a_in_predicate_position_is_rdf_type() -> None:
    assert parse_statement("W_BOX a Box") == (oro("W_BOX"), NamedNode(RDF + "type"), oro("Box"))


def test_a_elsewhere_is_a_bare_name() -> None:
    assert parse_statement("a p a") == (oro("a"), oro("p"), oro("a"))
    assert parse_term("a") == oro("a")


def test_blank_node() -> None:
    assert parse_statement("_:b1 p _:b2") == (BlankNode("b1"), oro("p"), BlankNode("b2"))


def test_a_name_starting_with_underscore_is_not_a_blank_node() -> None:
    assert parse_term("_private") == oro("_private")


# --- literals ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ('"Bob"', Literal("Bob")),
        ("'Bob'", Literal("Bob")),
        ('""', Literal("")),
        ('"Bob"@en', Literal("Bob", language="en")),
        ('"Bob"@en-GB', Literal("Bob", language="en-gb")),
        ('"""long\n"string" """', Literal('long\n"string" ')),
        ("'''it's'''", Literal("it's")),
        ('"1.5"^^xsd:double', Literal("1.5", datatype=xsd("double"))),
        (f'"x"^^<{EX}dt>', Literal("x", datatype=NamedNode(EX + "dt"))),
        ('"x"^^xsd:string', Literal("x")),
        ("42", Literal("42", datatype=xsd("integer"))),
        ("-3", Literal("-3", datatype=xsd("integer"))),
        ("+7", Literal("+7", datatype=xsd("integer"))),
        ("1.5", Literal("1.5", datatype=xsd("decimal"))),
        (".5", Literal(".5", datatype=xsd("decimal"))),
        ("1e3", Literal("1e3", datatype=xsd("double"))),
        ("1.5E-2", Literal("1.5E-2", datatype=xsd("double"))),
        ("true", Literal("true", datatype=xsd("boolean"))),
        ("false", Literal("false", datatype=xsd("boolean"))),
    ],
)
def test_literal_forms_in_object_position(text: str, expected: Literal) -> None:
    # numbers and booleans come out in the canonical form the store keeps
    assert parse_statement(f"x p {text}")[2] == canonical_literal(expected)
    assert parse_term(text) == canonical_literal(expected)


def test_numbers_come_out_in_the_canonical_form_the_store_keeps() -> None:
    # the store keeps "1e3" as "1000": parsing to the same form keeps memory and store equal
    assert [parse_term(t) for t in ("1e3", "+7", "007", "1.50")] == [
        Literal("1000", datatype=xsd("double")),
        Literal("7", datatype=xsd("integer")),
        Literal("7", datatype=xsd("integer")),
        Literal("1.5", datatype=xsd("decimal")),
    ]


def test_plain_string_literal_is_xsd_string() -> None:
    literal = parse_term('"Bob"')
    assert isinstance(literal, Literal)
    assert literal.datatype == xsd("string")


@pytest.mark.parametrize(
    ("escaped", "value"),
    [
        (r"\"", '"'),
        (r"\'", "'"),
        (r"\\", "\\"),
        (r"\n", "\n"),
        (r"\t", "\t"),
        (r"\r", "\r"),
        (r"\b", "\b"),
        (r"\f", "\f"),
        (r"\u00e9", "é"),
        (r"\U0001F600", "😀"),
        (r"\uD83D\uDE00", "😀"),
    ],
)
def test_string_escapes_are_decoded(escaped: str, value: str) -> None:
    assert parse_term(f'"a{escaped}b"') == Literal(f"a{value}b")


def test_a_number_followed_by_the_final_dot_stays_an_integer() -> None:
    assert parse_statement("x p 42 .")[2] == Literal("42", datatype=xsd("integer"))
    assert parse_statement("x p 42.")[2] == Literal("42", datatype=xsd("integer"))


def test_a_word_made_of_true_is_a_name() -> None:
    assert parse_term("trueish") == oro("trueish")
    assert parse_term(":true") == oro("true")


def test_a_literal_may_hold_spaces_and_a_final_dot_may_follow_it() -> None:
    assert parse_statement('x rdfs:label "the blue box" .')[2] == Literal("the blue box")
    assert parse_statement('x rdfs:label "box."@en.')[2] == Literal("box.", language="en")


# --- whitespace and the final dot ----------------------------------------------------------------


def test_surrounding_and_repeated_whitespace_is_ignored() -> None:
    assert parse_statement("  W_BOX \t isOn\n TABLE  ") == parse_statement("W_BOX isOn TABLE")


def test_a_trailing_dot_is_tolerated() -> None:
    assert parse_statement("W_BOX isOn TABLE .") == parse_statement("W_BOX isOn TABLE")


# --- syntax errors and their columns -------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "column", "reason"),
    [
        ("", 1, "empty statement"),
        ("   ", 1, "empty statement"),
        (" .", 1, "empty statement"),
        ('W_BOX isOn "unterminated', 12, "unterminated string literal"),
        ("W_BOX isOn 'unterminated", 12, "unterminated string literal"),
        ('W_BOX isOn """long', 12, "unterminated string literal"),
        ('W_BOX isOn "two\nlines"', 12, "unterminated string literal"),
        ("W_BOX isOn", 11, "expected 3 terms, found 2"),
        ("W_BOX isOn .", 12, "expected 3 terms, found 2"),
        ("W_BOX", 6, "expected 3 terms, found 1"),
        ("W_BOX isOn TABLE CHAIR", 18, "expected 3 terms, found 4"),
        ("W_BOX isOn TABLE CHAIR FLOOR", 18, "expected 3 terms, found 5"),
        ("W_BOX isOn TABLE,", 17, "unexpected character ','"),
        ("W_BOX is,On TABLE", 9, "unexpected character ','"),
        ("W_BOX isOn TABLE . .", 18, "unexpected character '.'"),
        ("W_BOX isOn TABLE . CHAIR", 18, "unexpected character '.'"),
        ("W_BOX isOn -x", 12, "unexpected character '-'"),
        ("W_BOX isOn oro:a:b", 17, "unexpected character ':'"),
        ('W_BOX isOn "a"b', 15, "unexpected character 'b'"),
        ('x p "a\\qb"', 7, "invalid escape sequence '\\\\q'"),
        ('x p "\\uD800"', 6, "invalid unicode escape '\\\\uD800'"),
        ('x p "\\U00110000"', 6, "invalid unicode escape '\\\\U00110000'"),
        (f"x p <{EX}a b>", 26, "invalid character ' ' in IRI"),
        (f"x p <{EX}a", 5, "unterminated IRI"),
        ('x p "x"@', 8, "invalid language tag"),
        ('x p "x"@-en', 8, "invalid language tag"),
        ('x p "x"^xsd:int', 8, "expected '^^' before a datatype"),
        ('x p "x"^^integer', 10, "expected a datatype IRI or prefixed name after '^^'"),
        ('x p "x"@en^^xsd:string', 11, "unexpected character '^'"),
        ("x p ?", 5, "expected a variable name after '?'"),
        ("x p _:", 5, "expected a blank node label after '_:'"),
    ],
)
def test_syntax_errors_name_the_statement_the_column_and_the_reason(
    text: str, column: int, reason: str
) -> None:
    error = parse_error(text)
    assert (error.statement, error.column, error.reason) == (text, column, reason)
    assert error.detail["column"] == column
    assert error.detail["statement"] == text


def test_a_relative_iri_is_refused() -> None:
    error = parse_error("x p <relative>")
    assert error.column == 5
    assert error.reason.startswith("invalid IRI <relative>")


def test_the_error_message_points_at_the_column() -> None:
    message = str(parse_error('W_BOX isOn "unterminated'))
    assert message.endswith('W_BOX isOn "unterminated\n' + " " * 11 + "^")


def test_unknown_prefix_names_the_prefix_at_its_column() -> None:
    with pytest.raises(UnknownPrefix) as info:
        parse_statement("foo:bar isOn TABLE")
    error = info.value
    assert error.column == 1
    assert "'foo'" in error.reason
    assert error.detail["prefix"] == "foo"
    assert error.statement == "foo:bar isOn TABLE"


def test_unknown_prefix_in_object_position_has_the_objects_column() -> None:
    with pytest.raises(UnknownPrefix) as info:
        parse_statement("W_BOX isOn ex:TABLE")
    assert info.value.column == 12


def test_unknown_prefix_of_a_datatype_has_the_datatypes_column() -> None:
    with pytest.raises(UnknownPrefix) as info:
        parse_statement('x p "1"^^foo:int')
    assert info.value.column == 10


def test_unknown_prefix_is_a_parse_error() -> None:
    assert issubclass(UnknownPrefix, ParseError)


def test_a_bare_name_without_a_default_namespace_is_an_unknown_prefix() -> None:
    with pytest.raises(UnknownPrefix) as info:
        parse_statement("ex:a b ex:c", {"ex": EX})
    assert info.value.column == 6
    assert info.value.detail["prefix"] == ""


# --- text that is no Unicode ---------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "column"),
    [
        ("W_BOX isOn \ud800", 12),
        ("\udfff isOn TABLE", 1),
        ('W_BOX hasColor "white\ud800"', 22),
        ('W_BOX hasColor """long\ud800"""', 23),
        ('W_BOX hasColor "x"@en\ud800', 22),
        ("<http://example.org/\ud800> isOn TABLE", 21),
        ("ex\ud800:a isOn TABLE", 3),
        ("W_BOX isOn TABLE \udc00", 18),
        ("W_BOX isOn TABLE . \ud800", 20),
    ],
)
def test_a_lone_surrogate_anywhere_is_a_parse_error_at_its_column(text: str, column: int) -> None:
    for parse in (parse_statement, parse_pattern):
        with pytest.raises(ParseError) as info:
            parse(text)
        error = info.value
        assert (error.statement, error.column) == (text, column)
        assert "lone surrogate" in error.reason
        assert repr(text) in error.message  # written out: the message itself can be encoded


def test_a_lone_surrogate_in_a_term_or_a_list_is_refused_too() -> None:
    with pytest.raises(ParseError):
        parse_term("\ud800")
    with pytest.raises(ParseError) as info:
        parse_statements(["A isOn B", "A isOn \ud800"])
    assert info.value.detail["index"] == 1
    with pytest.raises(ParseError):
        parse_patterns(["?x isOn \ud800"])


def test_a_surrogate_pair_written_as_escapes_is_one_character() -> None:
    # the escapes of a pair make one character; the pair's characters themselves are refused
    assert parse_statement('W_BOX hasColor "\\uD83D\\uDE00"')[2] == Literal("\U0001f600")
    with pytest.raises(ParseError):
        parse_statement('W_BOX hasColor "\ud83d\ude00"')


# --- ill-typed literals --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("literal", "datatype", "expected"),
    [
        ('"maybe"^^xsd:boolean', "xsd:boolean", "true, false, 1 or 0"),
        ('"1.5"^^xsd:integer', "xsd:integer", "an integer"),
        ('"256"^^xsd:unsignedByte', "xsd:unsignedByte", "0 to 255"),
        ('"abc"^^<http://www.w3.org/2001/XMLSchema#double>', "xsd:double", "NaN"),
        ('"2012-13-01"^^xsd:date', "xsd:date", "2012-09-10"),
        ('"2013-02-29T00:00:00"^^xsd:dateTime', "xsd:dateTime", "day 29 is not in month 2"),
        ('"a\\u0000"', "xsd:string", "not an XML character"),
        ('"a\x00"@en', "rdf:langString", "not an XML character"),
    ],
)
def test_an_ill_typed_literal_in_a_statement_is_refused_naming_it_and_its_datatype(
    literal: str, datatype: str, expected: str
) -> None:
    text = f"W_BOX hasValue {literal}"
    with pytest.raises(IllTypedLiteral) as info:
        parse_statement(text)
    error = info.value
    assert isinstance(error, InvalidStatement)
    assert error.detail["statement"] == text
    assert error.detail["column"] == 16
    assert error.detail["datatype"] == datatype
    assert repr(text) in error.message
    assert datatype in error.message and expected in error.message


def test_well_typed_literals_are_taken_in_their_canonical_form() -> None:
    assert parse_statement('W_BOX hasKnownLocation "1"^^xsd:boolean')[2] == Literal(True)
    assert parse_statement('W_BOX hasWeight "+042"^^xsd:int')[2] == Literal(42)
    assert parse_statement('W_BOX hasWeight "x"^^<http://example.org/t>')[2] == Literal(
        "x", datatype=NamedNode(EX + "t")
    )


def test_a_pattern_or_a_term_may_hold_an_ill_typed_literal() -> None:
    # it matches nothing that can be added, and a removal may name one a store kept from before
    bad = Literal("maybe", datatype=xsd("boolean"))
    assert parse_pattern('?x hasKnownLocation "maybe"^^xsd:boolean')[2] == bad
    assert parse_term('"maybe"^^xsd:boolean') == bad


# --- statements that parse but cannot be stored --------------------------------------------------


@pytest.mark.parametrize(
    ("text", "column", "position"),
    [
        ('"Bob" p o', 1, "subject"),
        ("42 p o", 1, "subject"),
        ("true p o", 1, "subject"),
        ('s "p" o', 3, "predicate"),
        ("s 42 o", 3, "predicate"),
        ("s _:p o", 3, "predicate"),
    ],
)
def test_a_misplaced_literal_or_blank_node_is_an_invalid_statement(
    text: str, column: int, position: str
) -> None:
    with pytest.raises(InvalidStatement) as info:
        parse_statement(text)
    error = info.value
    assert error.detail["statement"] == text
    assert error.detail["column"] == column
    assert error.detail["position"] == position
    assert position in error.message
    assert repr(text) in error.message


def test_a_misplaced_literal_in_a_pattern_is_an_invalid_statement_too() -> None:
    with pytest.raises(InvalidStatement):
        parse_pattern('"Bob" ?p ?o')


@pytest.mark.parametrize(("text", "column"), [("?x isOn TABLE", 1), ("W_BOX isOn *", 12)])
def test_a_variable_in_a_statement_is_an_invalid_statement(text: str, column: int) -> None:
    with pytest.raises(InvalidStatement) as info:
        parse_statement(text)
    assert info.value.detail["statement"] == text
    assert info.value.detail["column"] == column
    assert repr(text) in info.value.message


def test_a_statement_longer_than_max_chars_is_an_invalid_statement() -> None:
    text = "W_BOX rdfs:label " + '"' + "x" * 100 + '"'
    with pytest.raises(InvalidStatement) as info:
        parse_statement(text, max_chars=50)
    assert info.value.detail["length"] == len(text)
    assert info.value.detail["max_chars"] == 50
    assert "W_BOX rdfs:label" in info.value.message
    assert parse_statement(text, max_chars=len(text))[2] == Literal("x" * 100)


def test_the_default_limit_is_ten_thousand_characters() -> None:
    text = 'x p "' + "y" * 10_000 + '"'
    with pytest.raises(InvalidStatement):
        parse_statement(text)
    with pytest.raises(InvalidStatement):
        parse_pattern(text)
    with pytest.raises(InvalidStatement):
        parse_term(text[4:])


def test_a_non_string_statement_is_an_invalid_argument() -> None:
    with pytest.raises(InvalidArgument):
        parse_statement(42)  # type: ignore[arg-type]


def test_every_grammar_error_is_a_bad_request() -> None:
    for text in ("", "foo:x p o", "?x p o", '"x" p o'):
        with pytest.raises(BadRequest):
            parse_statement(text)


# --- patterns ------------------------------------------------------------------------------------


def test_pattern_variables_are_pyoxigraph_variables() -> None:
    assert parse_pattern("?who isOn ?what") == (Variable("who"), oro("isOn"), Variable("what"))


def test_pattern_may_hold_ground_terms_of_every_kind() -> None:
    assert parse_pattern('?x rdfs:label "Bob"@en .') == (
        Variable("x"),
        NamedNode(RDFS + "label"),
        Literal("Bob", language="en"),
    )


def test_each_star_in_a_pattern_is_a_fresh_generated_variable() -> None:
    s, p, o = parse_pattern("* * *")
    assert isinstance(s, Variable)
    assert isinstance(p, Variable)
    assert isinstance(o, Variable)
    assert len({s.value, p.value, o.value}) == 3
    assert all(is_generated_variable(v.value) for v in (s, p, o))


def test_stars_are_unique_across_the_patterns_of_one_set() -> None:
    patterns = parse_patterns(["?x isOn *", "* a Box", "?x isOn *"])
    stars = [t for pattern in patterns for t in pattern if isinstance(t, Variable)]
    names = [v.value for v in stars if is_generated_variable(v.value)]
    assert len(names) == 3
    assert len(set(names)) == 3


def test_a_repeated_star_pattern_is_served_from_the_cache_yet_renumbered() -> None:
    first, second = parse_patterns(["* isOn TABLE", "* isOn TABLE"])
    assert first[0] != second[0]
    assert first[1:] == second[1:]


def test_a_user_variable_may_not_take_a_generated_name() -> None:
    with pytest.raises(ParseError) as info:
        parse_pattern("?x p ?_star0")
    assert info.value.column == 6
    assert "reserved" in info.value.reason


def test_user_variables_resembling_generated_names_are_fine() -> None:
    assert parse_pattern("?_star p ?star0")[0] == Variable("_star")
    assert not is_generated_variable("_star")
    assert not is_generated_variable("star0")
    assert not is_generated_variable("_star0x")
    assert is_generated_variable("_star12")


def test_pattern_variables_lists_user_names_in_order_of_first_appearance() -> None:
    patterns = parse_patterns(["?who isOn *", "?what a ?class", "?who sees ?what"])
    assert pattern_variables(patterns) == ["who", "what", "class"]


def test_pattern_variables_of_ground_patterns_is_empty() -> None:
    assert pattern_variables(parse_patterns(["a b c", "* * *"])) == []


def test_a_variable_predicate_is_allowed_in_a_pattern() -> None:
    assert parse_pattern("W_BOX ?p ?o")[1] == Variable("p")


# --- all or nothing ------------------------------------------------------------------------------


def test_parse_statements_parses_every_statement_in_order() -> None:
    assert parse_statements(["a p b", "c q d"]) == [
        (oro("a"), oro("p"), oro("b")),
        (oro("c"), oro("q"), oro("d")),
    ]


def test_parse_statements_raises_on_the_first_bad_one_with_its_index() -> None:
    with pytest.raises(ParseError) as info:
        parse_statements(["a p b", "c q", "foo:x p o"])
    assert info.value.detail["index"] == 1
    assert info.value.detail["statement"] == "c q"
    assert info.value.detail["column"] == 4


def test_parse_statements_gives_the_index_of_an_invalid_statement_too() -> None:
    with pytest.raises(InvalidStatement) as info:
        parse_statements(["a p b", "c q d", "?x p o"])
    assert info.value.detail["index"] == 2


def test_parse_statements_gives_the_index_of_an_unknown_prefix() -> None:
    with pytest.raises(UnknownPrefix) as info:
        parse_statements(["a p b", "foo:x p o"])
    assert info.value.detail["index"] == 1
    assert info.value.detail["prefix"] == "foo"


def test_parse_patterns_raises_on_the_first_bad_one_with_its_index() -> None:
    with pytest.raises(ParseError) as info:
        parse_patterns(["?x p ?y", "?x p"])
    assert info.value.detail["index"] == 1


def test_parse_patterns_gives_the_index_of_an_overlong_pattern() -> None:
    with pytest.raises(InvalidStatement) as info:
        parse_patterns(["?x p ?y", "?x p " + "z" * 30], max_chars=20)
    assert info.value.detail["index"] == 1


def test_a_single_string_is_not_a_list_of_statements() -> None:
    with pytest.raises(InvalidArgument):
        parse_statements("a p b")
    with pytest.raises(InvalidArgument):
        parse_patterns("?x p ?y")


def test_an_empty_list_parses_to_an_empty_list() -> None:
    assert parse_statements([]) == []
    assert parse_patterns([]) == []


# --- single terms --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("W_BOX", oro("W_BOX")),
        ("rdf:type", NamedNode(RDF + "type")),
        (f"<{EX}x>", NamedNode(EX + "x")),
        ("_:b", BlankNode("b")),
        (' "Bob"@en ', Literal("Bob", language="en")),
    ],
)
def test_parse_term_reads_one_term(text: str, expected: Term) -> None:
    assert parse_term(text) == expected


@pytest.mark.parametrize(
    ("text", "column", "reason"),
    [
        ("", 1, "empty term"),
        ("W_BOX isOn", 7, "expected 1 term, found 2"),
        ("W_BOX.", 6, "unexpected character '.'"),
        ('"open', 1, "unterminated string literal"),
        ("  foo:x", 3, "unknown prefix 'foo'"),
    ],
)
def test_parse_term_errors_have_columns(text: str, column: int, reason: str) -> None:
    with pytest.raises(ParseError) as info:
        parse_term(text)
    assert (info.value.column, info.value.reason) == (column, reason)


@pytest.mark.parametrize("text", ["?x", "*"])
def test_parse_term_refuses_variables(text: str) -> None:
    with pytest.raises(InvalidStatement):
        parse_term(text)


# --- caching -------------------------------------------------------------------------------------


def test_repeated_statements_give_equal_results() -> None:
    assert parse_statement("W_BOX isOn TABLE") == parse_statement("W_BOX isOn TABLE")
    assert parse_statement("W_BOX isOn TABLE", dict(DEFAULT_PREFIXES)) == parse_statement(
        "W_BOX isOn TABLE"
    )


def test_a_cached_statement_still_refuses_being_read_as_a_pattern_with_bad_variables() -> None:
    parse_pattern("?x isOn TABLE")
    with pytest.raises(InvalidStatement):
        parse_statement("?x isOn TABLE")


# --- SPARQL text ---------------------------------------------------------------------------------


TRICKY_LITERALS = [
    Literal("plain"),
    Literal("with \"double\" and 'single' quotes"),
    Literal("back\\slash and \\u0022 and \\n written out"),
    Literal("new\nline, carriage\rreturn, tab\t"),
    Literal("unicode: été 😀 \u2028 \x00 \x7f"),
    Literal("# not a comment } not a brace ."),
    Literal('"""'),
    Literal("Bob", language="en"),
    Literal("Bob", language="en-GB"),
    Literal("1.5", datatype=xsd("double")),
    Literal("42", datatype=xsd("integer")),
    Literal("not a number", datatype=xsd("integer")),
    Literal("x", datatype=NamedNode(EX + "dt")),
]


def test_to_sparql_term_writes_each_kind() -> None:
    assert to_sparql_term(NamedNode(EX + "x")) == f"<{EX}x>"
    assert to_sparql_term(BlankNode("b1")) == "_:b1"
    assert to_sparql_term(Variable("x")) == "?x"
    assert to_sparql_term(Literal("Bob")) == '"Bob"'
    assert to_sparql_term(Literal("Bob", language="en")) == '"Bob"@en'
    assert to_sparql_term(Literal("1", datatype=xsd("integer"))) == f'"1"^^<{XSD}integer>'
    assert to_sparql_term(Literal('a"b\nc\\')) == r'"a\"b\nc\\"'


@pytest.mark.parametrize("literal", TRICKY_LITERALS, ids=str)
def test_literals_round_trip_through_sparql_insert_data(literal: Literal) -> None:
    store = Store()
    subject, predicate = NamedNode(EX + "s"), NamedNode(EX + "p")
    store.update(
        f"INSERT DATA {{ {to_sparql_term(subject)} {to_sparql_term(predicate)} "
        f"{to_sparql_term(literal)} }}"
    )
    (quad,) = store.quads_for_pattern(subject, predicate, None)
    assert quad.object == literal


@pytest.mark.parametrize(
    "text",
    [
        "W_BOX isOn TABLE",
        "_:b rdfs:label 'Bob'@en",
        'x p "quote \\" backslash \\\\ newline \\n tab \\t é \\u00e9"',
        "x p 1.5",
        "x p -3",
        "x p true",
        f"<{EX}s> <{EX}p> <{EX}o>",
    ],
)
def test_parsed_statements_round_trip_through_sparql_insert_data(text: str) -> None:
    triple = parse_statement(text)
    store = Store()
    store.update("INSERT DATA { " + " ".join(to_sparql_term(t) for t in triple) + " }")
    (quad,) = store
    got = (quad.subject, quad.predicate, quad.object)
    if isinstance(triple[0], BlankNode):  # INSERT DATA gives a blank node a fresh label
        assert isinstance(got[0], BlankNode)
        assert got[1:] == triple[1:]
    else:
        assert got == triple


def test_a_parsed_pattern_written_as_sparql_finds_its_matches() -> None:
    store = Store()
    store.update(
        "INSERT DATA { "
        + " ".join(to_sparql_term(t) for t in parse_statement('W_BOX rdfs:label "the \\"box\\""'))
        + " }"
    )
    pattern = parse_pattern('?x rdfs:label "the \\"box\\""')
    query = "SELECT ?x WHERE { " + " ".join(to_sparql_term(t) for t in pattern) + " }"
    rows = list(store.query(query))  # type: ignore[arg-type]
    assert [row["x"] for row in rows] == [oro("W_BOX")]


def test_a_generated_variable_is_valid_sparql() -> None:
    store = Store()
    store.update(f"INSERT DATA {{ <{EX}s> <{EX}p> <{EX}o> }}")
    terms: list[PatternTerm] = list(parse_patterns(["* * *"])[0])
    query = "SELECT * WHERE { " + " ".join(to_sparql_term(t) for t in terms) + " }"
    assert len(list(store.query(query))) == 1  # type: ignore[arg-type]


# --- properties ----------------------------------------------------------------------------------

_languages = st.from_regex(r"[a-z]{2,3}(-[A-Z]{2})?", fullmatch=True)
_datatypes = st.sampled_from([xsd("string"), xsd("integer"), xsd("double"), NamedNode(EX + "d")])


@st.composite
def literals(draw: st.DrawFn) -> Literal:
    value = draw(st.text())
    kind = draw(st.sampled_from(["plain", "language", "typed"]))
    if kind == "language":
        return Literal(value, language=draw(_languages))
    if kind == "typed":
        return Literal(value, datatype=draw(_datatypes))
    return Literal(value)


@given(literals())
def test_any_literal_round_trips_through_its_sparql_form(literal: Literal) -> None:
    assert parse_term(to_sparql_term(literal)) == canonical_literal(literal)


#: XML 1.1 characters: what an ``xsd:string`` (or a language string) may hold
_xml_text = st.text(st.characters(codec="utf-8", exclude_characters="\x00\ufffe\uffff"))


@st.composite
def well_typed_literals(draw: st.DrawFn) -> Literal:
    """Literals whose text is a value of their datatype (what a statement may hold)."""
    kind = draw(st.sampled_from(["plain", "language", "integer", "double", "other"]))
    if kind == "language":
        return Literal(draw(_xml_text), language=draw(_languages))
    if kind == "integer":
        return Literal(str(draw(st.integers())), datatype=xsd("integer"))
    if kind == "double":
        text = draw(
            st.from_regex(
                r"[+-]?[0-9]{1,5}(\.[0-9]{0,4})?([eE][+-]?[0-9]{1,2})?|INF|-INF|NaN", fullmatch=True
            )
        )
        return Literal(text, datatype=xsd("double"))
    if kind == "other":  # a datatype of no XSD: any text
        return Literal(draw(st.text()), datatype=NamedNode(EX + "d"))
    return Literal(draw(_xml_text))


@given(well_typed_literals())
def test_any_well_typed_literal_round_trips_as_the_object_of_a_statement(
    literal: Literal,
) -> None:
    text = f"W_BOX rdfs:label {to_sparql_term(literal)} ."
    assert parse_statement(text)[2] == canonical_literal(literal)


@given(st.from_regex(r"[A-Za-z_][A-Za-z0-9_\-]*", fullmatch=True))
def test_any_simple_name_is_a_bare_name(name: str) -> None:
    if name in ("true", "false"):
        return
    assert parse_term(name) == oro(name)


_fragments = st.sampled_from(
    [*"ab:_?*.<>\"'\\@^ \n\t-+09eé{}", '"""', "'''", "\\u", "http://", "^^", "xsd:", "rdf:"]
)


@given(st.one_of(st.text(), st.lists(_fragments, max_size=20).map("".join)))
def test_any_text_parses_or_raises_a_bad_request_with_a_column_inside_it(text: str) -> None:
    for parse in (parse_statement, parse_pattern, parse_term):
        try:
            parse(text)
        except (ParseError, InvalidStatement) as error:
            column = error.detail.get("column")
            if column is not None:
                assert 1 <= column <= len(text) + 1


def test_many_stars_across_many_patterns_stay_unique() -> None:
    patterns = parse_patterns(["* * *"] * 20)
    names = [t.value for pattern in patterns for t in pattern if isinstance(t, Variable)]
    assert len(set(names)) == 60
    assert all(is_generated_variable(name) for name in names)
