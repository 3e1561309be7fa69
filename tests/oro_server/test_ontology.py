"""The bundled common-sense ontology, loading ontology files, and rdflib term conversion."""

from __future__ import annotations

import logging
from pathlib import Path

import pyoxigraph as ox
import pytest
import rdflib
from hypothesis import given
from hypothesis import strategies as st

from oro_server.exceptions import OntologyError
from oro_server.namespaces import OWL, RDF, RDFS, XSD, V, oro
from oro_server.ontology import (
    COMMONSENSE_PATH,
    Ontology,
    describe,
    load_ontology,
    parse_rdf_file,
    rdflib_to_term,
    term_to_rdflib,
)
from oro_server.types import BlankNode, Literal, NamedNode, Term, Triple

SUBCLASS = V.subClassOf
A = V.type


def xsd(local: str) -> NamedNode:
    return NamedNode(XSD + local)


@pytest.fixture(scope="module")
def commonsense() -> frozenset[Triple]:
    return load_ontology([]).triples


# --- the bundled common-sense ontology -------------------------------------------------------

CLASSES = {
    "SpatialThing": V.Thing,
    "PhysicalObject": oro("SpatialThing"),
    "Agent": oro("PhysicalObject"),
    "Robot": oro("Agent"),
    "Human": oro("Agent"),
    "Furniture": oro("PhysicalObject"),
    "Table": oro("Furniture"),
    "Shelf": oro("Furniture"),
    "Chair": oro("Furniture"),
    "Container": oro("PhysicalObject"),
    "MovableObject": oro("PhysicalObject"),
    "Box": oro("Container"),
    "Trashbin": oro("Container"),
    "Location": oro("SpatialThing"),
    "Area": oro("Location"),
}
OBJECT_PROPERTIES = (
    "isAt",
    "isOn",
    "isIn",
    "isUnder",
    "isNextTo",
    "sees",
    "isVisibleBy",
    "looksAt",
    "isLookedAtBy",
    "pointsAt",
    "isLeftOf",
    "isRightOf",
    "isInFrontOf",
    "isBehind",
    "isReachableBy",
    "isInArea",
)
DATATYPE_PROPERTIES = ("isMoving", "hasKnownLocation", "hasColor")

AXIOMS: list[Triple] = [
    (oro("Agent"), V.disjointWith, oro("Furniture")),
    (oro("Agent"), V.disjointWith, oro("Container")),
    (oro("MovableObject"), V.disjointWith, oro("Agent")),
    (oro("MovableObject"), V.disjointWith, oro("Furniture")),
    (oro("Robot"), V.disjointWith, oro("Human")),
    (oro("isAt"), V.domain, oro("PhysicalObject")),
    (oro("isOn"), V.subPropertyOf, oro("isAt")),
    (oro("isIn"), V.subPropertyOf, oro("isAt")),
    (oro("isUnder"), V.inverseOf, oro("isOn")),
    (oro("isNextTo"), A, V.SymmetricProperty),
    (oro("sees"), V.domain, oro("Agent")),
    (oro("isVisibleBy"), V.inverseOf, oro("sees")),
    (oro("looksAt"), V.domain, oro("Agent")),
    (oro("isLookedAtBy"), V.inverseOf, oro("looksAt")),
    (oro("pointsAt"), V.domain, oro("Agent")),
    (oro("isReachableBy"), V.range, oro("Agent")),
    (oro("isInArea"), V.range, oro("Area")),
    (oro("isMoving"), V.range, xsd("boolean")),
    (oro("hasKnownLocation"), A, V.DatatypeProperty),
    (oro("hasKnownLocation"), A, V.FunctionalProperty),
    (oro("hasKnownLocation"), V.range, xsd("boolean")),
    (oro("hasColor"), V.range, xsd("string")),
]


def test_the_bundled_file_is_found_through_the_package() -> None:
    assert COMMONSENSE_PATH.name == "commonsense.ttl"
    assert COMMONSENSE_PATH.is_file()
    assert load_ontology([]).sources == (str(COMMONSENSE_PATH),)


def test_the_ontology_has_a_header(commonsense: frozenset[Triple]) -> None:
    headers = [s for s, p, o in commonsense if p == A and o == V.Ontology]
    assert len(headers) == 1
    assert any(s == headers[0] and p == V.label for s, p, _ in commonsense)


@pytest.mark.parametrize(("name", "parent"), CLASSES.items())
def test_class_hierarchy(commonsense: frozenset[Triple], name: str, parent: NamedNode) -> None:
    assert (oro(name), A, V.OwlClass) in commonsense
    assert (oro(name), SUBCLASS, parent) in commonsense


@pytest.mark.parametrize("triple", AXIOMS, ids=lambda t: " ".join(str(x) for x in t))
def test_axioms(commonsense: frozenset[Triple], triple: Triple) -> None:
    assert triple in commonsense


@pytest.mark.parametrize("name", OBJECT_PROPERTIES)
def test_object_properties_are_declared(commonsense: frozenset[Triple], name: str) -> None:
    assert (oro(name), A, V.ObjectProperty) in commonsense


@pytest.mark.parametrize("name", DATATYPE_PROPERTIES)
def test_datatype_properties_are_declared(commonsense: frozenset[Triple], name: str) -> None:
    assert (oro(name), A, V.DatatypeProperty) in commonsense


def test_nothing_more_is_declared(commonsense: frozenset[Triple]) -> None:
    def declared(kind: NamedNode) -> set[str]:
        return {
            s.value.removeprefix(oro("").value)
            for s, p, o in commonsense
            if p == A and o == kind and isinstance(s, NamedNode)
        }

    assert declared(V.OwlClass) == set(CLASSES)
    assert declared(V.ObjectProperty) == set(OBJECT_PROPERTIES)
    assert declared(V.DatatypeProperty) == set(DATATYPE_PROPERTIES)


def test_no_transitivity_and_no_perspective_inverses(commonsense: frozenset[Triple]) -> None:
    assert not [t for t in commonsense if t[1] == A and t[2] == V.TransitiveProperty]
    inverses = {(s, o) for s, p, o in commonsense if p == V.inverseOf}
    assert inverses == {
        (oro("isUnder"), oro("isOn")),
        (oro("isVisibleBy"), oro("sees")),
        (oro("isLookedAtBy"), oro("looksAt")),
    }
    perspective = {oro(n) for n in ("isLeftOf", "isRightOf", "isInFrontOf", "isBehind")}
    for s, p, _ in commonsense:
        if s in perspective:
            assert p in (A, V.label, V.comment)
    assert {s for s, p, o in commonsense if p == A and o == V.FunctionalProperty} == {
        oro("hasKnownLocation")
    }


def test_no_individuals(commonsense: frozenset[Triple]) -> None:
    assert describe(load_ontology([])).individuals == 0
    assert not any(s == V.myself for s, _, _ in commonsense)


def test_every_class_and_property_has_an_english_label_and_a_comment(
    commonsense: frozenset[Triple],
) -> None:
    names = [*CLASSES, *OBJECT_PROPERTIES, *DATATYPE_PROPERTIES]
    for name in names:
        labels = [o for s, p, o in commonsense if s == oro(name) and p == V.label]
        comments = [o for s, p, o in commonsense if s == oro(name) and p == V.comment]
        assert [lbl for lbl in labels if isinstance(lbl, Literal) and lbl.language == "en"], name
        assert [c for c in comments if isinstance(c, Literal) and c.language == "en"], name
    assert (oro("isNextTo"), V.label, Literal("is next to", language="en")) in commonsense
    assert (oro("Trashbin"), V.label, Literal("trashbin", language="en")) in commonsense


def test_describe_the_common_sense_ontology() -> None:
    summary = describe(load_ontology([]))
    assert summary.problems == []
    assert summary.classes == len(CLASSES)
    assert summary.object_properties == len(OBJECT_PROPERTIES)
    assert summary.datatype_properties == len(DATATYPE_PROPERTIES)
    assert summary.individuals == 0
    # 15 subClassOf, 5 disjointWith; 5 domains, 5 ranges, 2 subPropertyOf, 3 inverseOf,
    # 2 characteristics
    assert summary.axioms == 15 + 5 + 17
    assert summary.triples == len(load_ontology([]).triples)


# --- extra files -----------------------------------------------------------------------------

ORO_STYLE_OWL = """<?xml version="1.0"?>
<!DOCTYPE rdf:RDF [
    <!ENTITY owl "http://www.w3.org/2002/07/owl#" >
    <!ENTITY xsd "http://www.w3.org/2001/XMLSchema#" >
    <!ENTITY rdfs "http://www.w3.org/2000/01/rdf-schema#" >
    <!ENTITY rdf "http://www.w3.org/1999/02/22-rdf-syntax-ns#" >
    <!ENTITY oro "http://kb.openrobots.org#" >
]>
<rdf:RDF xmlns="http://kb.openrobots.org#"
     xml:base="http://kb.openrobots.org"
     xmlns:rdfs="http://www.w3.org/2000/01/rdf-schema#"
     xmlns:oro="http://kb.openrobots.org#"
     xmlns:owl="http://www.w3.org/2002/07/owl#"
     xmlns:xsd="http://www.w3.org/2001/XMLSchema#"
     xmlns:rdf="http://www.w3.org/1999/02/22-rdf-syntax-ns#">
    <owl:Ontology rdf:about="">
        <rdfs:comment>A test ontology in the style of oro.owl.</rdfs:comment>
    </owl:Ontology>

    <!-- http://kb.openrobots.org#climbsOn -->
    <owl:ObjectProperty rdf:about="#climbsOn">
        <rdfs:label xml:lang="en">climbs on</rdfs:label>
        <rdfs:domain rdf:resource="#Monkey"/>
        <rdfs:subPropertyOf rdf:resource="#isOn"/>
    </owl:ObjectProperty>

    <owl:DatatypeProperty rdf:about="#age">
        <rdf:type rdf:resource="&owl;FunctionalProperty"/>
        <rdfs:label xml:lang="en">age</rdfs:label>
        <rdfs:range rdf:resource="&xsd;int"/>
    </owl:DatatypeProperty>

    <owl:Class rdf:about="#Animal">
        <rdfs:label xml:lang="en">animal</rdfs:label>
        <rdfs:subClassOf rdf:resource="&oro;PhysicalObject"/>
    </owl:Class>

    <owl:Class rdf:about="#Monkey">
        <rdfs:label>Monkey</rdfs:label>
        <rdfs:subClassOf rdf:resource="#Animal"/>
    </owl:Class>

    <Monkey rdf:about="#baboon">
        <rdfs:label xml:lang="en">baboon monkey</rdfs:label>
        <rdfs:label xml:lang="fr">babouin</rdfs:label>
        <age rdf:datatype="&xsd;int">35</age>
        <climbsOn rdf:resource="#banana_tree"/>
    </Monkey>

    <rdf:Description>
        <rdf:type rdf:resource="&owl;AllDifferent"/>
        <owl:distinctMembers rdf:parseType="Collection">
            <rdf:Description rdf:about="#baboon"/>
            <rdf:Description rdf:about="#banana_tree"/>
        </owl:distinctMembers>
    </rdf:Description>
</rdf:RDF>
"""


def write(tmp_path: Path, name: str, text: str) -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_an_oro_style_rdf_xml_file_loads_alongside_the_common_sense(
    tmp_path: Path, commonsense: frozenset[Triple]
) -> None:
    path = write(tmp_path, "animals.owl", ORO_STYLE_OWL)
    ontology = load_ontology([path])
    assert ontology.sources == (str(COMMONSENSE_PATH), str(path))
    assert commonsense <= ontology.triples
    for triple in [
        (oro("climbsOn"), A, V.ObjectProperty),
        (oro("climbsOn"), V.label, Literal("climbs on", language="en")),
        (oro("climbsOn"), V.subPropertyOf, oro("isOn")),
        (oro("climbsOn"), V.domain, oro("Monkey")),
        (oro("age"), A, V.FunctionalProperty),
        (oro("age"), V.range, xsd("int")),
        (oro("Monkey"), A, V.OwlClass),
        (oro("Monkey"), V.label, Literal("Monkey")),
        (oro("Monkey"), SUBCLASS, oro("Animal")),
        (oro("Animal"), SUBCLASS, oro("PhysicalObject")),
        (oro("baboon"), A, oro("Monkey")),
        (oro("baboon"), V.label, Literal("babouin", language="fr")),
        (oro("baboon"), oro("age"), Literal("35", datatype=xsd("int"))),
        (oro("baboon"), oro("climbsOn"), oro("banana_tree")),
        (NamedNode("http://kb.openrobots.org"), A, V.Ontology),
    ]:
        assert triple in ontology.triples, triple
    lists = [o for s, p, o in ontology.triples if p == NamedNode(OWL + "distinctMembers")]
    assert len(lists) == 1
    assert isinstance(lists[0], BlankNode)
    assert (lists[0], V.first, oro("baboon")) in ontology.triples

    summary = describe(ontology)
    assert summary.classes == len(CLASSES) + 2
    assert summary.object_properties == len(OBJECT_PROPERTIES) + 1
    assert summary.datatype_properties == len(DATATYPE_PROPERTIES) + 1
    assert summary.individuals == 1
    assert summary.sources == ontology.sources
    assert summary.problems == []


def test_without_the_common_sense_ontology(tmp_path: Path) -> None:
    path = write(tmp_path, "animals.rdf", ORO_STYLE_OWL)
    ontology = load_ontology([path], commonsense=False)
    assert ontology.sources == (str(path),)
    assert (oro("Monkey"), SUBCLASS, oro("Animal")) in ontology.triples
    assert (oro("Agent"), SUBCLASS, oro("PhysicalObject")) not in ontology.triples
    # Without the common-sense ontology, PhysicalObject and isOn are not declared.
    problems = describe(ontology).problems
    assert any("class PhysicalObject is used" in p for p in problems)
    assert any("property isOn is used" in p for p in problems)


def test_rdf_xml_that_pyoxigraph_rejects_is_read_by_rdflib(
    tmp_path: Path, caplog: pytest.LogCaptureFixture
) -> None:
    # Text inside an empty property element: rdflib ignores it, pyoxigraph refuses it.
    path = write(
        tmp_path,
        "lenient.rdf",
        f"""<?xml version="1.0"?>
<rdf:RDF xmlns:rdf="{RDF}" xmlns:rdfs="{RDFS}" xml:base="http://kb.openrobots.org">
  <rdf:Description rdf:about="#Cup">
    <rdfs:subClassOf rdf:resource="#Container">stray text</rdfs:subClassOf>
  </rdf:Description>
</rdf:RDF>
""",
    )
    with caplog.at_level(logging.WARNING, logger="oro_server.ontology"):
        triples = parse_rdf_file(path)
    assert triples == [(oro("Cup"), SUBCLASS, oro("Container"))]
    assert str(path) in caplog.text


def test_json_ld_loads_via_rdflib(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = write(
        tmp_path,
        "mugs.jsonld",
        """{
  "@context": {"oro": "http://kb.openrobots.org#",
               "rdfs": "http://www.w3.org/2000/01/rdf-schema#",
               "xsd": "http://www.w3.org/2001/XMLSchema#"},
  "@graph": [
    {"@id": "oro:Mug", "@type": "http://www.w3.org/2002/07/owl#Class",
     "rdfs:subClassOf": {"@id": "oro:Container"},
     "rdfs:label": {"@value": "mug", "@language": "en"}},
    {"@id": "oro:MUG_1", "@type": "oro:Mug",
     "oro:hasColor": "white",
     "oro:weight": {"@value": "0.3", "@type": "xsd:double"},
     "oro:isOn": {"@id": "_:somewhere"}}
  ]
}
""",
    )
    ontology = load_ontology([path])
    triples = ontology.triples
    with monkeypatch.context() as patch:

        def no_oxigraph(*args: object, **kwargs: object) -> None:
            raise AssertionError("JSON-LD must be parsed by rdflib")

        patch.setattr(ox, "parse", no_oxigraph)
        again = parse_rdf_file(path)
    assert len(again) == 7
    assert {t for t in again if not isinstance(t[2], BlankNode)} <= triples
    assert (oro("Mug"), A, V.OwlClass) in triples
    assert (oro("Mug"), SUBCLASS, oro("Container")) in triples
    assert (oro("Mug"), V.label, Literal("mug", language="en")) in triples
    assert (oro("MUG_1"), oro("hasColor"), Literal("white")) in triples
    assert (oro("MUG_1"), oro("weight"), Literal("0.3", datatype=xsd("double"))) in triples
    [(_, _, somewhere)] = [t for t in triples if t[:2] == (oro("MUG_1"), oro("isOn"))]
    assert isinstance(somewhere, BlankNode)


def test_blank_nodes_are_not_shared_between_files(tmp_path: Path) -> None:
    a = write(tmp_path, "a.ttl", "<http://e/a> <http://e/p> _:x .\n")
    b = write(tmp_path, "b.ttl", "<http://e/b> <http://e/p> _:x .\n")
    c = write(tmp_path, "c.jsonld", '{"@id": "http://e/c", "http://e/p": {"@id": "_:x"}}')
    d = write(tmp_path, "d.jsonld", '{"@id": "http://e/d", "http://e/p": {"@id": "_:x"}}')
    ontology = load_ontology([a, b, c, d], commonsense=False)
    objects = {o for _, _, o in ontology.triples}
    assert len(objects) == 4


def test_relative_iris_resolve_against_the_file(tmp_path: Path) -> None:
    path = write(tmp_path, "relative.ttl", "<#a> <#p> <#b> .\n")
    [(s, _, _)] = parse_rdf_file(path)
    assert s == NamedNode(path.resolve().as_uri() + "#a")


@pytest.mark.parametrize("name", ["plain.nt", "plain.n3", "plain.turtle", "PLAIN.TTL"])
def test_other_triple_syntaxes(tmp_path: Path, name: str) -> None:
    path = write(tmp_path, name, f'<{oro("").value}Cup> <{RDFS}label> "cup"@en .\n')
    assert parse_rdf_file(path) == [(oro("Cup"), V.label, Literal("cup", language="en"))]


def test_turtle_saved_as_owl(tmp_path: Path) -> None:
    path = write(
        tmp_path, "protege.owl", f"@prefix oro: <{oro('').value}> .\noro:a oro:b oro:c .\n"
    )
    assert parse_rdf_file(path) == [(oro("a"), oro("b"), oro("c"))]


# --- errors ----------------------------------------------------------------------------------


def test_broken_turtle_names_the_file_and_the_line(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        "broken.ttl",
        "@prefix oro: <http://kb.openrobots.org#> .\noro:a oro:b oro:c .\noro:d oro:e .\n",
    )
    with pytest.raises(OntologyError) as caught:
        load_ontology([path])
    error = caught.value
    assert str(path) in error.message
    assert "line 3" in error.message
    assert "Turtle" in error.message
    assert error.detail["line"] == 3
    assert error.detail["path"] == str(path)


def test_broken_rdf_xml_names_the_file_and_the_line(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        "broken.owl",
        f'<?xml version="1.0"?>\n<rdf:RDF xmlns:rdf="{RDF}">\n<owl:Class>\n</rdf:RDF>\n',
    )
    with pytest.raises(OntologyError) as caught:
        parse_rdf_file(path)
    assert str(path) in caught.value.message
    assert "RDF/XML" in caught.value.message
    assert caught.value.detail["line"] is not None
    assert f"line {caught.value.detail['line']}" in caught.value.message


def test_broken_json_ld_names_the_file_and_the_line(tmp_path: Path) -> None:
    path = write(tmp_path, "broken.jsonld", '{"@id": "http://e/a",\n "http://e/p": [1,}\n')
    with pytest.raises(OntologyError) as caught:
        parse_rdf_file(path)
    assert str(path) in caught.value.message
    assert "line 2" in caught.value.message


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nowhere.ttl"
    with pytest.raises(OntologyError, match="does not exist") as caught:
        load_ontology([path])
    assert str(path) in caught.value.message


def test_a_directory_is_not_a_file(tmp_path: Path) -> None:
    path = tmp_path / "dir.ttl"
    path.mkdir()
    with pytest.raises(OntologyError, match="not a file"):
        parse_rdf_file(path)


def test_unknown_extension(tmp_path: Path) -> None:
    path = write(tmp_path, "notes.txt", "hello")
    with pytest.raises(OntologyError, match="unknown extension") as caught:
        parse_rdf_file(path)
    assert str(path) in caught.value.message


@pytest.mark.parametrize("name", ["data.trig", "data.nq"])
def test_datasets_are_refused(tmp_path: Path, name: str) -> None:
    path = write(tmp_path, name, "<http://e/a> <http://e/p> <http://e/b> .\n")
    with pytest.raises(OntologyError, match="single graph"):
        parse_rdf_file(path)


def test_named_graphs_in_json_ld_are_refused(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        "graph.jsonld",
        '{"@id": "http://e/g", "@graph": [{"@id": "http://e/a", "http://e/p": "v"}]}',
    )
    with pytest.raises(OntologyError, match="named graph"):
        parse_rdf_file(path)


def test_n3_formulas_are_refused(tmp_path: Path) -> None:
    path = write(tmp_path, "rules.n3", "{ <http://e/a> <http://e/p> <http://e/b> } => { } .\n")
    with pytest.raises(OntologyError) as caught:
        parse_rdf_file(path)
    assert str(path) in caught.value.message


def test_owl_xml_is_refused_clearly(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        "owlxml.owl",
        '<?xml version="1.0"?>\n<Ontology xmlns="http://www.w3.org/2002/07/owl#" '
        'ontologyIRI="http://e/o"/>\n',
    )
    with pytest.raises(OntologyError, match="OWL/XML"):
        parse_rdf_file(path)


# --- describe --------------------------------------------------------------------------------


def test_describe_reports_problems(tmp_path: Path) -> None:
    path = write(
        tmp_path,
        "sloppy.ttl",
        f"""@prefix oro: <{oro("").value}> .
@prefix owl: <{OWL}> .
@prefix rdfs: <{RDFS}> .
@prefix xsd: <{XSD}> .
oro:Cup a owl:Class ; rdfs:subClassOf oro:Vessel .
oro:Tasse a owl:Class ; rdfs:label "tasse"@fr .
oro:holds a owl:ObjectProperty ; rdfs:label "holds"@en ; rdfs:range xsd:string .
oro:volume a owl:DatatypeProperty ; rdfs:label "volume"@en ; rdfs:range oro:Cup .
oro:CUP_1 a oro:Cup ; oro:fills oro:CUP_2 .
""",
    )
    summary = describe(load_ontology([path], commonsense=False))
    assert summary.problems == sorted(summary.problems)
    problems = "\n".join(summary.problems)
    assert "class Vessel is used (rdfs:subClassOf of Cup) but never declared" in problems
    assert "class Cup has no rdfs:label" in problems
    assert "class Tasse has no English rdfs:label" in problems
    assert "object property holds has the datatype range xsd:string" in problems
    assert "datatype property volume has the range Cup, which is not a datatype" in problems
    assert "property fills is used" in problems
    assert summary.individuals == 1
    assert summary.classes == 2


def test_describe_an_empty_ontology() -> None:
    summary = describe(Ontology(frozenset(), ()))
    assert (summary.triples, summary.classes, summary.axioms, summary.problems) == (0, 0, 0, [])


# --- term conversion -------------------------------------------------------------------------

LANGUAGE_TAGS = st.builds(
    lambda language, script, region: language + script + region,
    st.from_regex(r"[a-z]{2,3}", fullmatch=True),
    st.sampled_from(["", "-Latn", "-Cyrl"]),
    st.sampled_from(["", "-US", "-GB", "-fr", "-419"]),
)
IRIS = st.from_regex(
    r"http://example\.org/[A-Za-z0-9_/-]{0,20}(#[A-Za-z0-9_-]{0,10})?", fullmatch=True
).map(NamedNode)
TYPED_LITERALS = st.one_of(
    st.integers().map(lambda i: Literal(str(i), datatype=xsd("integer"))),
    st.sampled_from(["true", "false", "1", "0"]).map(lambda b: Literal(b, datatype=xsd("boolean"))),
    st.from_regex(r"-?0[0-9]{0,3}\.[0-9]{1,4}", fullmatch=True).map(
        lambda d: Literal(d, datatype=xsd("decimal"))
    ),
    st.builds(lambda text, iri: Literal(text, datatype=iri), st.text(), IRIS),
)
TERMS: st.SearchStrategy[Term] = st.one_of(
    IRIS,
    st.from_regex(r"[A-Za-z][A-Za-z0-9]{0,15}", fullmatch=True).map(BlankNode),
    st.text().map(Literal),
    st.builds(lambda text, tag: Literal(text, language=tag), st.text(), LANGUAGE_TAGS),
    TYPED_LITERALS,
)


@given(TERMS)
def test_terms_round_trip_through_rdflib(term: Term) -> None:
    node = term_to_rdflib(term)
    back = rdflib_to_term(node)
    assert back == term
    assert type(back) is type(term)


@given(st.text(), LANGUAGE_TAGS)
def test_rdflib_literals_round_trip(text: str, tag: str) -> None:
    for node in (
        rdflib.Literal(text),
        rdflib.Literal(text, lang=tag),
        rdflib.Literal(text, datatype=rdflib.URIRef("http://example.org/dt"), normalize=False),
    ):
        back = term_to_rdflib(rdflib_to_term(node))
        assert back.eq(node)
        assert back == node
        assert str(back) == text


def test_term_conversion_details() -> None:
    assert term_to_rdflib(Literal("01", datatype=xsd("integer"))) == rdflib.Literal(
        "01", datatype=rdflib.XSD.integer, normalize=False
    )
    assert str(term_to_rdflib(Literal("01", datatype=xsd("integer")))) == "01"
    assert term_to_rdflib(Literal("x")) == rdflib.Literal("x")
    assert rdflib_to_term(rdflib.Literal("x", datatype=rdflib.XSD.string)) == Literal("x")
    assert rdflib_to_term(rdflib.Literal("x", lang="en-US")) == Literal("x", language="en-us")
    assert rdflib_to_term(rdflib.BNode("b0")) == BlankNode("b0")
    assert rdflib_to_term(rdflib.URIRef(OWL + "Thing")) == V.Thing


def test_what_cannot_be_converted() -> None:
    with pytest.raises(OntologyError, match="Variable"):
        rdflib_to_term(rdflib.Variable("x"))
    with pytest.raises(OntologyError):
        rdflib_to_term(rdflib.URIRef("http://example.org/a b"))
    directional = Literal("x", language="en", direction=ox.BaseDirection.LTR)
    with pytest.raises(OntologyError, match="directional"):
        term_to_rdflib(directional)
