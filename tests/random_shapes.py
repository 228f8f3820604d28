"""Seeded random SHACL shapes graphs and data graphs, for comparing the engines.

``shapes_graph(rnd)`` writes a Turtle shapes graph drawing on every SHACL Core target, path
and constraint component (nested shapes, qualified value shapes with siblings, closed shapes,
severities, messages, deactivation) and a few SPARQL-based constraints; ``data_graph(rnd)``
writes small data of several datatypes, language tags, ill-typed literals, blank nodes and a
subclass chain in the data. Both draw on one small vocabulary so the shapes meet the data.

Left out on purpose, where the engines differ for reasons docs/shapes.md gives: the inverse
of a sequence, cycles of blank nodes (pyshacl's rendering of them depends on the order it
met them in), one literal in two cases of language tag (``"Rex"@en``, ``"Rex"@EN``: one
term to rdflib, rendered as either), ``LANG() = "en"`` and ``DATATYPE()`` of an integer
subtype in SPARQL (pyoxigraph lower-cases tags and stores ``xsd:byte`` as ``xsd:integer``).
"""

from __future__ import annotations

import random

PREFIXES = """
@prefix sh:   <http://www.w3.org/ns/shacl#> .
@prefix rdf:  <http://www.w3.org/1999/02/22-rdf-syntax-ns#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix owl:  <http://www.w3.org/2002/07/owl#> .
@prefix xsd:  <http://www.w3.org/2001/XMLSchema#> .
@prefix ex:   <http://example.org/ns#> .
"""
#: ex:C below ex:B below ex:A in the ontology; ex:D below ex:C in the data
ONTOLOGY = """
ex:A a owl:Class .
ex:B a owl:Class ; rdfs:subClassOf ex:A .
ex:C a owl:Class ; rdfs:subClassOf ex:B .
ex:E a owl:Class ; rdfs:label "E"@en .
ex:p a owl:ObjectProperty ; rdfs:label "p" .
ex:n0 a owl:NamedIndividual, ex:A ; ex:q "from the ontology" .
"""
PREDICATES = ["ex:p", "ex:q", "ex:r"]
#: paths and targets may also read the ontology's statements (inoculated, as pyshacl does)
SCHEMA = ["rdf:type", "rdfs:subClassOf", "rdfs:label"]
CLASSES = ["ex:A", "ex:B", "ex:C", "ex:D", "ex:E"]
NODES = [f"ex:n{i}" for i in range(5)]
LITERALS = [
    "1", "2", "5", '"x"^^xsd:integer', "2.5", '"7"^^xsd:decimal', "1.5e0", '"a"', '"b"',
    '"Rex"@en', '"rex"@en-GB', '"Rex"@fr', '"2019-05-01"^^xsd:date', '"2020-13-45"^^xsd:date',
    "true", '"yes"^^xsd:boolean', '"12"', '"a\\nb"', '"01"^^xsd:integer', '"Bello"@EN',
    '"Rex"^^xsd:string', '"2019-05-01T10:00:00"^^xsd:dateTime', '"10:00:00"^^xsd:time',
    "-3", '"NaN"^^xsd:double', '"INF"^^xsd:double', '"abc"^^ex:custom', '"1"^^xsd:boolean',
    '"1.0"^^xsd:decimal', '"255"^^xsd:unsignedByte', '"300"^^xsd:byte', '""',
]
BOUNDS = ["1", "2", "2.5", '"b"', '"2019-06-01"^^xsd:date', '"3"^^xsd:decimal', "1.0e0",
          '"2019-05-01T12:00:00"^^xsd:dateTime', '"09:00:00"^^xsd:time', '"x"^^xsd:integer']
PATTERNS = ["^R", "x$", "ex", "^[0-9]+$", "rex", "^a|b$", "^a$", "N"]
FLAGS = ["i", "m", "s", "x", "im", "q"]
LANGUAGES = ['( "en" )', '( "en" "fr-CA" )', '( "EN" )', '( "*" )', '( "en-gb" )', '( "fr" )']
DATATYPES = ["xsd:integer", "xsd:string", "xsd:boolean", "xsd:date", "rdf:langString",
             "xsd:decimal", "rdfs:Literal", "xsd:double", "xsd:dateTime", "xsd:time",
             "xsd:byte", "xsd:unsignedByte", "ex:custom", "xsd:anyURI"]
KINDS = ["sh:IRI", "sh:BlankNode", "sh:Literal", "sh:BlankNodeOrIRI", "sh:BlankNodeOrLiteral",
         "sh:IRIOrLiteral"]
SPARQL_NODE = [
    '''SELECT $this ?value WHERE { $this ex:p ?value . FILTER (isLiteral(?value)) }''',
    '''SELECT $this WHERE { $this a ex:B . FILTER NOT EXISTS { $this ex:q ?x } }''',
    '''SELECT $this ?path ?value WHERE { $this ?path ?value . FILTER (?path = ex:r) }''',
    '''SELECT $this ?value WHERE { $this ex:q ?value .
        FILTER (langMatches(lang(?value), "en")) }''',
    '''SELECT $this (COUNT(?v) AS ?n) WHERE { $this ex:p ?v } GROUP BY $this
        HAVING (COUNT(?v) > 1)''',
    '''SELECT ?this WHERE { ?this a/rdfs:subClassOf* ex:A .
        FILTER NOT EXISTS { ?this ex:p ?x } }''',
    '''SELECT $this WHERE { OPTIONAL { $this ex:r ?x } FILTER (!BOUND(?x)) }''',
]
SPARQL_PROPERTY = [
    '''SELECT $this ?value WHERE { $this $PATH ?value . FILTER (isIRI(?value)) }''',
    '''SELECT $this ?value WHERE { $this $PATH ?value . FILTER NOT EXISTS { ?value a ?t } }''',
    '''SELECT $this ?value WHERE { $this $PATH ?value .
        FILTER (isLiteral(?value) && datatype(?value) = xsd:string) }''',
    '''SELECT $this WHERE { $this a ?t . FILTER NOT EXISTS { $this $PATH ?any } }''',
]


class _Shapes:
    def __init__(self, rnd: random.Random) -> None:
        self.rnd = rnd
        self.defs: list[str] = []
        self.count = 0

    def name(self) -> str:
        self.count += 1
        return f"ex:S{self.count}"

    def path(self, depth: int = 0) -> str:
        rnd = self.rnd
        if depth > 1 or rnd.random() < 0.55:
            return rnd.choice(SCHEMA if rnd.random() < 0.1 else PREDICATES)
        kind = rnd.choice(["inverse", "sequence", "alternative", "star", "plus", "optional"])
        if kind == "inverse":  # of a predicate: pyshacl walks ^(a/b) as ^a/^b (docs/shapes.md)
            return f"[ sh:inversePath {rnd.choice(PREDICATES)} ]"
        if kind in ("sequence", "alternative"):
            parts = " ".join(self.path(depth + 1) for _ in range(rnd.randint(2, 3)))
            return f"( {parts} )" if kind == "sequence" else f"[ sh:alternativePath ( {parts} ) ]"
        word = {"star": "zeroOrMore", "plus": "oneOrMore", "optional": "zeroOrOne"}[kind]
        return f"[ sh:{word}Path {self.path(depth + 1)} ]"

    def ref(self, depth: int, prop: bool | None = None) -> str:
        """A nested shape: inline (a blank node) or named."""
        rnd = self.rnd
        is_property = rnd.random() < 0.4 if prop is None else prop
        # a nested SPARQL constraint may meet a literal focus node: its $PATH is a predicate
        # (rdflib walks a path from a literal whose value is false as from any node)
        sparql = rnd.random() < 0.2
        body = self.body(is_property, depth + 1, path_depth=2 if sparql else 0)
        if sparql:
            body += " ; " + self.sparql(is_property)
        if rnd.random() < 0.5:
            return f"[ {body} ]"
        name = self.name()
        kind = "sh:PropertyShape" if is_property else "sh:NodeShape"
        # a named nested shape may have targets of its own: it is top-level as well
        targets = "".join(f" ; {t}" for t in self.targets()) if rnd.random() < 0.15 else ""
        self.defs.append(f"{name} a {kind}{targets} ; {body} .")
        return name

    def constraints(self, is_property: bool, depth: int) -> list[str]:
        rnd = self.rnd
        out: list[str] = []
        kinds = ["class", "datatype", "nodeKind", "range", "length", "pattern", "languageIn",
                 "pair", "hasValue", "in", "closed"]
        if is_property:
            kinds += ["minCount", "maxCount", "uniqueLang", "lessThan", "qualified", "minCount"]
        if depth < 2:
            kinds += ["not", "logic", "node", "property", "property"]
            if not is_property:
                kinds.append("siblings")
        for kind in rnd.sample(sorted(set(kinds)), rnd.randint(1, 3)):
            if kind == "class":
                out.append("sh:class " + ", ".join(rnd.sample(CLASSES, rnd.randint(1, 2))))
            elif kind == "datatype":
                out.append(f"sh:datatype {rnd.choice(DATATYPES)}")
            elif kind == "nodeKind":
                out.append(f"sh:nodeKind {rnd.choice(KINDS)}")
            elif kind in ("minCount", "maxCount"):
                out.append(f"sh:{kind} {rnd.randint(0, 3)}")
            elif kind == "range":
                which = rnd.choice(["minInclusive", "minExclusive", "maxInclusive", "maxExclusive"])
                out.append(f"sh:{which} " + ", ".join(rnd.sample(BOUNDS, rnd.randint(1, 2))))
            elif kind == "length":
                out.append(f"sh:{rnd.choice(['minLength', 'maxLength'])} {rnd.randint(0, 5)}")
            elif kind == "pattern":
                out.append("sh:pattern " + ", ".join(
                    f'"{p}"' for p in rnd.sample(PATTERNS, rnd.randint(1, 2))))
                if rnd.random() < 0.5:
                    out.append(f'sh:flags "{rnd.choice(FLAGS)}"')
            elif kind == "languageIn":
                out.append(f"sh:languageIn {rnd.choice(LANGUAGES)}")
            elif kind == "uniqueLang":
                out.append(f"sh:uniqueLang {rnd.choice(['true', 'false'])}")
            elif kind == "pair":
                which = rnd.choice(["equals", "disjoint"])
                out.append(f"sh:{which} {rnd.choice(PREDICATES)}")
            elif kind == "lessThan":
                which = rnd.choice(["lessThan", "lessThanOrEquals"])
                out.append(f"sh:{which} {rnd.choice(PREDICATES)}")
            elif kind == "hasValue":
                out.append(f"sh:hasValue {rnd.choice(NODES + LITERALS[:10])}")
            elif kind == "in":
                members = rnd.sample(NODES + LITERALS, rnd.randint(1, 4))
                out.append(f"sh:in ( {' '.join(members)} )")
            elif kind == "closed":
                out.append(f"sh:closed {rnd.choice(['true', 'true', 'false'])}")
                if rnd.random() < 0.5:
                    ignored = " ".join(rnd.sample(PREDICATES + ["rdf:type"], rnd.randint(1, 2)))
                    out.append(f"sh:ignoredProperties ( {ignored} )")
            elif kind == "not":
                out.append(f"sh:not {self.ref(depth)}")
            elif kind == "logic":
                which = rnd.choice(["and", "or", "xone"])
                members = " ".join(self.ref(depth) for _ in range(rnd.randint(1, 3)))
                out.append(f"sh:{which} ( {members} )")
            elif kind == "node":
                out.append(f"sh:node {self.ref(depth, prop=False)}")
            elif kind == "property":
                out.append(f"sh:property {self.ref(depth, prop=True)}")
            elif kind == "siblings":  # qualified value shapes that must be disjoint
                path = rnd.choice(PREDICATES)
                for count in ("qualifiedMinCount", "qualifiedMaxCount"):
                    out.append(f"sh:property [ sh:path {path} ; sh:qualifiedValueShape "
                               f"{self.ref(depth + 1, prop=False)} ; sh:{count} "
                               f"{rnd.randint(0, 2)} ; sh:qualifiedValueShapesDisjoint true ]")
            elif kind == "qualified":
                out.append(f"sh:qualifiedValueShape {self.ref(depth + 1, prop=False)}")
                if rnd.random() < 0.7:
                    out.append(f"sh:qualifiedMinCount {rnd.randint(0, 2)}")
                if rnd.random() < 0.6:
                    out.append(f"sh:qualifiedMaxCount {rnd.randint(0, 2)}")
                if not any(o.startswith("sh:qualifiedM") for o in out):
                    out.append("sh:qualifiedMinCount 1")
                if rnd.random() < 0.5:
                    out.append("sh:qualifiedValueShapesDisjoint true")
        return out

    def decorations(self) -> list[str]:
        rnd = self.rnd
        out = []
        if rnd.random() < 0.2:
            severity = rnd.choice(["sh:Warning", "sh:Info", "sh:Violation", "ex:Severe"])
            out.append(f"sh:severity {severity}")
        if rnd.random() < 0.1:
            out.append(f"sh:deactivated {rnd.choice(['true', 'false'])}")
        if rnd.random() < 0.25:
            out.append(rnd.choice(['sh:message "bad {$this}"', 'sh:message "no"@en, "non"@fr',
                                   'sh:message "value {?value}"', 'sh:message "at {?path}"']))
        return out

    def body(self, is_property: bool, depth: int, path_depth: int = 0) -> str:
        parts = [f"sh:path {self.path(path_depth)}"] if is_property else []
        parts += self.constraints(is_property, depth)
        parts += self.decorations()
        return " ; ".join(parts)

    def targets(self) -> list[str]:
        rnd = self.rnd
        out = []
        for _ in range(rnd.randint(1, 2)):
            kind = rnd.choice(["class", "node", "subjects", "objects"])
            if kind == "class":
                out.append(f"sh:targetClass {rnd.choice(CLASSES)}")
            elif kind == "node":
                out.append(f"sh:targetNode {', '.join(rnd.sample(NODES + ['1'], 2))}")
            elif kind == "subjects":
                pool = SCHEMA if rnd.random() < 0.1 else PREDICATES
                out.append(f"sh:targetSubjectsOf {rnd.choice(pool)}")
            else:
                pool = SCHEMA if rnd.random() < 0.1 else PREDICATES
                out.append(f"sh:targetObjectsOf {rnd.choice(pool)}")
        return out

    def sparql(self, is_property: bool) -> str:
        rnd = self.rnd
        query = rnd.choice(SPARQL_PROPERTY if is_property else SPARQL_NODE)
        message = rnd.choice(["", ' ; sh:message "sparql {?value}"',
                              ' ; sh:message "{$this} has {?n}"'])
        return f"sh:sparql [ sh:prefixes ex:onto ; sh:select '''{query}'''{message} ]"

    def top(self) -> str:
        rnd = self.rnd
        is_property = rnd.random() < 0.5
        if not is_property and rnd.random() < 0.15:  # an implicit class target
            cls = rnd.choice(["ex:B", "ex:C", "ex:D"])
            kind = rnd.choice(["rdfs:Class", "owl:Class"])
            return f"{cls} a {kind}, sh:NodeShape ; {self.body(False, 0)} ."
        name = self.name()
        kind = "sh:PropertyShape" if is_property else "sh:NodeShape"
        sparql = rnd.random() < 0.2
        # pyshacl's $PATH breaks on a modifier of a modifier; rdflib walks a path from a
        # literal whose value is false (0, "yes"^^xsd:boolean) as from any node; pyoxigraph
        # walks zero steps only from nodes of the graph: SPARQL shapes get at most one
        # modifier and target only nodes of the data that are not literals (docs/shapes.md)
        targets = [t for t in self.targets()
                   if not (sparql and ("ObjectsOf" in t or "targetNode" in t))]
        parts = [f"{name} a {kind}", *(targets or ["sh:targetClass ex:A"]),
                 self.body(is_property, 0, path_depth=1 if sparql else 0)]
        if sparql:
            parts.append(self.sparql(is_property))
        return " ; ".join(parts) + " ."


def shapes_graph(rnd: random.Random) -> str:
    """A random shapes graph, Turtle without the prefixes (``PREFIXES``)."""
    gen = _Shapes(rnd)
    tops = [gen.top() for _ in range(rnd.randint(1, 3))]
    onto = ('ex:onto a owl:Ontology ; sh:declare [ sh:prefix "ex" ; '
            'sh:namespace "http://example.org/ns#"^^xsd:anyURI ] , [ sh:prefix "xsd" ; '
            'sh:namespace "http://www.w3.org/2001/XMLSchema#"^^xsd:anyURI ] .')
    return "\n".join([onto, *tops, *gen.defs])


def data_graph(rnd: random.Random) -> str:
    """Random small data: typed and untyped nodes, every kind of literal, blank nodes."""
    lines = ["ex:D rdfs:subClassOf ex:C ."]
    if rnd.random() < 0.3:  # more of the hierarchy in the data, perhaps a cycle
        lines.append(f"{rnd.choice(CLASSES)} rdfs:subClassOf {rnd.choice(CLASSES)} .")
    subjects = NODES + ["_:b0", "_:b1"]
    for node in subjects:
        for _ in range(rnd.choice([0, 1, 1, 2])):
            lines.append(f"{node} a {rnd.choice(CLASSES)} .")
        for p in PREDICATES:
            for _ in range(rnd.choice([0, 0, 1, 1, 2, 3])):
                # a blank node links to no blank node: pyshacl renders a cycle of them
                # differently by the order it met them in (docs/shapes.md)
                linked = NODES if node.startswith("_:") else subjects
                pool = linked if rnd.random() < 0.4 else LITERALS
                lines.append(f"{node} {p} {rnd.choice(pool)} .")
    return "\n".join(lines)
