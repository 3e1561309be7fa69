"""A small T-box that exercises every rule the reasoner supports, shared by the reasoner tests."""

from __future__ import annotations

from pyoxigraph import Literal, NamedNode

from oro_server.namespaces import XSD, V, oro
from oro_server.types import Triple

BOX, CONTAINER, TRASHBIN, PHYSICAL = (
    oro("Box"),
    oro("Container"),
    oro("Trashbin"),
    oro("PhysicalObject"),
)
TABLE_C, FURNITURE, AGENT, HUMAN, ACTOR = (
    oro("Table"),
    oro("Furniture"),
    oro("Agent"),
    oro("Human"),
    oro("Actor"),
)
IS_AT, IS_ON, IS_IN, IS_UNDER = oro("isAt"), oro("isOn"), oro("isIn"), oro("isUnder")
NEXT_TO, NEAR, PART_OF = oro("isNextTo"), oro("isNear"), oro("isPartOf")
REACHABLE_BY, OWNER, HAS_ID, KNOWN = (
    oro("isReachableBy"),
    oro("hasOwner"),
    oro("hasId"),
    oro("hasKnownLocation"),
)

TBOX: list[Triple] = [
    (BOX, V.subClassOf, CONTAINER),
    (TRASHBIN, V.subClassOf, CONTAINER),
    (CONTAINER, V.subClassOf, PHYSICAL),
    (TABLE_C, V.subClassOf, FURNITURE),
    (FURNITURE, V.subClassOf, PHYSICAL),
    (HUMAN, V.subClassOf, AGENT),
    (AGENT, V.equivalentClass, ACTOR),
    (AGENT, V.disjointWith, FURNITURE),
    (IS_ON, V.subPropertyOf, IS_AT),
    (IS_IN, V.subPropertyOf, IS_AT),
    (IS_UNDER, V.inverseOf, IS_ON),
    (IS_AT, V.domain, PHYSICAL),
    (NEXT_TO, V.type, V.SymmetricProperty),
    (NEAR, V.equivalentProperty, NEXT_TO),
    (PART_OF, V.type, V.TransitiveProperty),
    (REACHABLE_BY, V.range, AGENT),
    (OWNER, V.type, V.FunctionalProperty),
    (HAS_ID, V.type, V.InverseFunctionalProperty),
    (KNOWN, V.type, V.FunctionalProperty),
    (KNOWN, V.range, NamedNode(XSD + "boolean")),
]

INDIVIDUALS = [oro(name) for name in ("A", "B", "C", "D", "E")]
CLASSES = [BOX, CONTAINER, TRASHBIN, PHYSICAL, TABLE_C, FURNITURE, AGENT, HUMAN, ACTOR]
OBJECT_PROPERTIES = [IS_AT, IS_ON, IS_IN, IS_UNDER, NEXT_TO, NEAR, PART_OF, REACHABLE_BY, OWNER]
TRUE, FALSE = Literal(True), Literal(False)
