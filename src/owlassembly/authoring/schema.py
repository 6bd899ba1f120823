"""The product authoring format: YAML in, a validated :class:`Model` out.

A product file describes part types with their affordances, connection types, assemblage types,
the target assemblage and, optionally, an initial scene (paper §2.1: the parts, assemblages and
simulation ontologies in one file). Names become IRIs in the product namespace. Every error is a
:class:`~owlassembly.errors.LoadError` naming the file, the line (from the YAML node marks) and the
field, e.g. ``plane.yaml:42: connections.WingOnBody.consumes[1]: unknown affordance type 'WingSlideF'``.

Top-level keys (``?`` = optional)::

    product:           name, namespace (IRI ending in # or /), prefix, ontology?, label?, comment?, version?
    affordance_types?: {Name: {type?, grasp?, parent?, label?, comment?}}   shared / general affordance types
    parts:             {Name: {parent?, abstract?, graspable?, label?, comment?, colour?, cad?, affordances?}}
        parent:        part types and/or MobilePart (the default) / FixedPart (holders, fixtures)
        abstract:      a general class (variants are its sub-types); not allowed in the scene
        affordances:   [{name, type?, count?, grasp?, parent?, label?, comment?}]
                       with type / grasp / parent the entry defines an affordance type, without them it
                       offers one defined elsewhere; type: SlideInAffordanceM|F, ScrewAffordanceM|F,
                       SnapInAffordanceM|F (or a list, e.g. a bolt thread that also slides into a holder)
        grasp:         {kind: PinchGrasp | [PinchGrasp, TopGrasp] ..., force (N), opening (m),
                        contact? "x y z", pregrasp? "x y z qx qy qz qw", pose? "x y z qx qy qz qw"}
    connections:       {Name: {kind: slide|screw|snap, holder?: false, consumes: [AffType | {type, count}],
                               blocks?: [...], transform: {reference: PartType, translation?, quaternion?},
                               label?, comment?}}
    assemblages:       {Name: {connection, parts?, requires?, parents?, label?, comment?}}
                       or {Name: {extends: Assemblage, parts?, parents?, ...}}
        parts:         the direct parts (default: the owners of the consumed affordances); with extends,
                       sub-types of inherited parts (note: the reference planner may pick a part of the
                       general type before it sees such a refinement, reference §6.3 #3)
        requires:      sub-assemblages built first (usesConnection exactly 1 (C and linksAssemblage some X))
        parents:       assemblages built on top (linkedByAssemblage exactly 1 X)
    target:            the assemblage type of the finished product
    scene?:            parts: {Name: {type, pose?: "x y z" | {translation, quaternion?, relative_to?}}}
                       connections?: {Name: {type, parts: [ScenePart, ...]}}   (consume the parts' free
                                     affordances of the consumed types, in the order listed)
                       assemblages?: {Name: {type, connection, established?: true}}
"""

from __future__ import annotations

import difflib
import math
import re
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import yaml

from .. import limits
from ..errors import LoadError
from ..vocab import PROJECT_ONTOLOGIES

if TYPE_CHECKING:
    from .validate import Index

# ---------------------------------------------------------------------------------- vocabulary
#: YAML affordance type names -> local names of classes in the assembly ontology (oa:).
ASSEMBLY_AFFORDANCE_TYPES: dict[str, str] = {
    "SlideInAffordanceM": "MaleSlidingAffordance", "SlideInAffordanceF": "FemaleSlidingAffordance",
    "ScrewAffordanceM": "MaleScrewingAffordance", "ScrewAffordanceF": "FemaleScrewingAffordance",
    "SnapInAffordanceM": "MaleSnappingAffordance", "SnapInAffordanceF": "FemaleSnappingAffordance",
    "SlideInAffordance": "SlidingAffordance", "ScrewAffordance": "ScrewingAffordance",
    "SnapInAffordance": "SnappingAffordance", "AssemblyAffordance": "AssemblyAffordance",
}
for _local in ("MaleSlidingAffordance", "FemaleSlidingAffordance", "SlidingAffordance",
               "MaleScrewingAffordance", "FemaleScrewingAffordance", "ScrewingAffordance",
               "MaleSnappingAffordance", "FemaleSnappingAffordance", "SnappingAffordance"):
    ASSEMBLY_AFFORDANCE_TYPES[_local] = _local

#: Grasp classes of the assembly ontology (usable in ``grasp.kind`` and in ``type``).
GRASP_TYPES: tuple[str, ...] = ("GraspingAffordance", "PowerGrasp", "CylindricalGrasp", "SphericalGrasp",
                                "PrecisionGrasp", "PinchGrasp", "TripodGrasp", "TopGrasp", "SideGrasp")

CONNECTION_KINDS = {"slide": "SlideInConnection", "screw": "ScrewConnection", "snap": "SnapInConnection"}
BUILTIN_PART_PARENTS = ("MobilePart", "FixedPart")

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_\-]*$")
_PREFIX = re.compile(r"^[A-Za-z][A-Za-z0-9_\-]*$")
_IRI = re.compile(r"^[A-Za-z][A-Za-z0-9+.\-]*:[^\s<>\"{}|\\^`]*$")
_RESERVED_PREFIXES = {"rdf", "rdfs", "owl", "xsd", "oa", "oag"}


# ---------------------------------------------------------------------------------- model
@dataclass
class Where:
    """Where a value was written: file, 1-based line and field path (for later, semantic errors)."""

    file: str
    line: int | None
    path: str

    def error(self, message: str, hint: str | None = None) -> LoadError:
        return LoadError(f"{self.path}: {message}", file=self.file, line=self.line, hint=hint)


@dataclass
class Grasp:
    kinds: tuple[str, ...]
    force: float
    opening: float
    contact: tuple[float, ...] | None = None
    pregrasp: tuple[float, ...] | None = None
    pose: tuple[float, ...] | None = None
    where: Where | None = None


@dataclass
class AffordanceType:
    name: str
    assembly_kinds: tuple[str, ...]   # oa: local names of assembly affordance classes
    grasp_kinds: tuple[str, ...]      # oa: local names of grasp classes (from type and grasp.kind)
    parent: str | None
    grasp: Grasp | None
    label: str | None
    comment: str | None
    where: Where
    parent_where: Where | None = None


@dataclass
class Offer:
    affordance: str
    count: int
    where: Where


@dataclass
class PartType:
    name: str
    parents: tuple[str, ...]          # part types or built-ins (MobilePart, FixedPart)
    abstract: bool
    graspable: bool
    label: str | None
    comment: str | None
    colour: str | None
    cad: str | None
    offers: list[Offer]
    where: Where
    parent_where: Where | None = None


@dataclass
class Consume:
    affordance: str
    count: int
    where: Where


@dataclass
class Transform:
    reference: str
    translation: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]
    where: Where


@dataclass
class ConnectionType:
    name: str
    kind: str                          # slide | screw | snap
    holder: bool
    consumes: list[Consume]
    blocks: list[Consume]
    transform: Transform
    label: str | None
    comment: str | None
    where: Where
    #: ``transforms: [...]``: the connection type this one is a copy of, and which copy (1, 2, ...)
    family: tuple[str, int] | None = None


@dataclass
class PartRef:
    part: str
    count: int
    where: Where


@dataclass
class AssemblageType:
    name: str
    connection: str | None
    extends: str | None
    parts: list[PartRef] | None
    requires: list[tuple[str, Where]]
    parents: list[tuple[str, Where]]
    label: str | None
    comment: str | None
    where: Where
    connection_where: Where | None = None
    extends_where: Where | None = None
    #: required assemblage type -> how many copies are required (``requires: [{type: X, count: n}]``);
    #: expanded into numbered copies by :func:`owlassembly.authoring.repeat.expand_counts`
    counts: dict[str, int] = field(default_factory=dict)
    #: ``repeat: X, count: n``: this assemblage type is the last of n copies of X
    repeat: tuple[str, int, Where] | None = None
    #: the assemblage type this one was copied from (``count``/``repeat``), and which copy it is
    copy_of: tuple[str, int] | None = None
    #: which copy this is, for a connection type with one transform per copy (``transforms:``):
    #: a copy's number; the last copy, n, for ``repeat: X, count: n``
    copy_number: int | None = None


@dataclass
class Pose:
    translation: tuple[float, float, float]
    quaternion: tuple[float, float, float, float]
    relative_to: str | None
    where: Where


@dataclass
class ScenePart:
    name: str
    type: str
    pose: Pose | None
    label: str | None
    where: Where
    type_where: Where | None = None


@dataclass
class SceneConnection:
    name: str
    type: str
    parts: list[tuple[str, Where]]
    where: Where
    type_where: Where | None = None


@dataclass
class SceneAssemblage:
    name: str
    type: str
    connection: str
    established: bool
    where: Where
    type_where: Where | None = None
    connection_where: Where | None = None


@dataclass
class Scene:
    parts: dict[str, ScenePart]
    connections: dict[str, SceneConnection]
    assemblages: dict[str, SceneAssemblage]
    where: Where


@dataclass
class Model:
    name: str
    namespace: str
    prefix: str
    ontology: str
    label: str | None
    comment: str | None
    version: str | None
    affordances: dict[str, AffordanceType]
    parts: dict[str, PartType]
    connections: dict[str, ConnectionType]
    assemblages: dict[str, AssemblageType]
    target: str
    scene: Scene | None
    source: str
    index: Index | None = None   # the validate.Index computed when the model was validated
    #: warnings of the checks (file:line: path: warning: ...), e.g. affordances no connection consumes
    warnings: list[str] = field(default_factory=list)
    #: a connection type with ``transforms: [...]`` -> its copies N1 ... Nn (one per transform)
    connection_families: dict[str, list[str]] = field(default_factory=dict)


# ---------------------------------------------------------------------------------- YAML nodes
_CONSTRUCTOR = yaml.constructor.SafeConstructor()

#: the tags a product file may use (all implicit: YAML resolves plain scalars to them)
_TAGS = {f"tag:yaml.org,2002:{t}" for t in ("str", "int", "float", "bool", "null", "map", "seq", "merge",
                                              "timestamp")}


class _BoundedLoader(yaml.SafeLoader):
    """SafeLoader that refuses, with the line, what a product file never needs and what could
    exhaust the stack or the memory: nesting deeper than :data:`limits.MAX_YAML_DEPTH`, aliases
    (``*name``: a shared node could be walked exponentially often) and tags other than the plain
    YAML ones (``!!python/name:...``, ``!!binary``, ``!custom``)."""

    def __init__(self, stream) -> None:
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            raise yaml.composer.ComposerError(None, None, f"YAML aliases (*{event.anchor}) are not supported; "
                                              "write the value out", event.start_mark)
        self._depth += 1
        try:
            if self._depth > limits.MAX_YAML_DEPTH:
                raise yaml.composer.ComposerError(None, None, f"nested deeper than {limits.MAX_YAML_DEPTH} "
                                                  "levels", event.start_mark)
            node = super().compose_node(parent, index)
        finally:
            self._depth -= 1
        if node.tag not in _TAGS:
            tag = node.tag.replace("tag:yaml.org,2002:", "!!")
            raise yaml.composer.ComposerError(None, None, f"the YAML tag {tag} is not supported in a product "
                                              "file; remove it (plain values, lists and mappings only)",
                                              node.start_mark)
        return node


class Y:
    """A composed YAML node with its field path, for typed access with precise errors."""

    def __init__(self, node: yaml.Node, path: str, file: str, budget: list | None = None) -> None:
        self.node, self.path, self.file = node, path, file
        self.keyline: int | None = None   # line of the mapping key this value belongs to
        #: the counts read so far in this file (shared by every node of it)
        self.budget = budget if budget is not None else [0]

    @property
    def line(self) -> int:
        """The line of the key this value belongs to (block mappings start on the next line), else
        the value's own line."""
        return self.keyline if self.keyline is not None else self.node.start_mark.line + 1

    @property
    def where(self) -> Where:
        return Where(self.file, self.line, self.path)

    def error(self, message: str, hint: str | None = None) -> LoadError:
        return LoadError(f"{self.path}: {message}" if self.path else message, file=self.file, line=self.line,
                         hint=hint)

    def _kind(self) -> str:
        n = self.node
        if isinstance(n, yaml.MappingNode):
            return "a mapping"
        if isinstance(n, yaml.SequenceNode):
            return "a list"
        v = self.value()
        return "empty" if v is None else f"{type(v).__name__} {v!r}"

    def value(self):
        if not isinstance(self.node, yaml.ScalarNode):
            raise self.error(f"expected a single value, got {self._kind()}")
        try:
            return _CONSTRUCTOR.construct_object(self.node)
        except (yaml.YAMLError, ValueError, OverflowError) as e:
            raise self.error(f"cannot read the value {self.node.value[:40]!r}: {getattr(e, 'problem', None) or e}") from e

    def is_map(self) -> bool:
        return isinstance(self.node, yaml.MappingNode)

    def is_seq(self) -> bool:
        return isinstance(self.node, yaml.SequenceNode)

    def is_null(self) -> bool:
        return isinstance(self.node, yaml.ScalarNode) and self.node.tag == "tag:yaml.org,2002:null"

    def child(self, key: str) -> str:
        return f"{self.path}.{key}" if self.path else key

    def map(self, what: str = "a mapping") -> dict[str, Y]:
        """Keys -> nodes, in file order. Duplicate keys are errors (YAML would silently keep the last)."""
        if self.is_null():
            return {}
        if not self.is_map():
            raise self.error(f"expected {what}, got {self._kind()}")
        out: dict[str, Y] = {}
        for knode, vnode in self.node.value:
            kline = knode.start_mark.line + 1
            if knode.tag == "tag:yaml.org,2002:merge":
                raise LoadError(f"{self.child('<<')}: YAML merge keys are not supported", file=self.file, line=kline)
            if not isinstance(knode, yaml.ScalarNode):
                raise LoadError(f"{self.path or 'document'}: keys must be plain names", file=self.file, line=kline)
            key = Y(knode, self.path, self.file).value()
            if not isinstance(key, str):
                shown = knode.value
                raise LoadError(f"{self.child(shown)}: the key {shown!r} is read by YAML as "
                                f"{type(key).__name__} {key!r}, not as a name; quote it ('{shown}')",
                                file=self.file, line=kline)
            if key in out:
                raise LoadError(f"{self.child(key)}: duplicate key {key!r} (first given on line {out[key].keyline})",
                                file=self.file, line=kline)
            y = Y(vnode, self.child(key), self.file, self.budget)
            y.keyline = kline
            out[key] = y
        return out

    def seq(self, what: str = "a list") -> list[Y]:
        if self.is_null():
            return []
        if not self.is_seq():
            raise self.error(f"expected {what}, got {self._kind()}")
        return [Y(n, f"{self.path}[{i}]", self.file, self.budget) for i, n in enumerate(self.node.value)]

    def seq_or_one(self) -> list[Y]:
        """A list, or a single value treated as a one-element list."""
        if self.is_seq():
            return self.seq()
        return [self]

    def text(self) -> str:
        v = self.value()
        if not isinstance(v, str) or not v.strip():
            raise self.error(f"expected a text, got {self._kind()}")
        return v.strip()

    def name(self, what: str = "name") -> str:
        v = self.value()
        if not isinstance(v, str) and isinstance(self.node, yaml.ScalarNode) and self.node.style is None:
            raise self.error(f"{what} {self.node.value!r} is read by YAML as {type(v).__name__} {v!r}, not as "
                             f"a name; quote it ('{self.node.value}')")
        if not isinstance(v, str) or not _NAME.match(v):
            raise self.error(f"{what} {v!r} is not a valid name (letters, digits, '_' and '-', not starting "
                             "with a digit)")
        return v

    def flag(self) -> bool:
        v = self.value()
        if not isinstance(v, bool):
            raise self.error(f"expected true or false, got {self._kind()}")
        return v

    def number(self, *, positive: bool = False, non_negative: bool = False) -> float:
        v = self.value()
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.error(f"expected a number, got {self._kind()}")
        if positive and v <= 0:
            raise self.error(f"must be greater than 0, got {v}")
        if non_negative and v < 0:
            raise self.error(f"must not be negative, got {v}")
        return float(v)

    def count(self) -> int:
        v = self.value()
        if isinstance(v, bool) or not isinstance(v, int) or v < 1:
            raise self.error(f"expected a whole number of at least 1, got {self._kind()}")
        return self.count_of(v)

    def count_of(self, v: int) -> int:
        """Check a number of copies against the limits (and add it to the file's budget)."""
        if v > limits.MAX_COUNT:
            raise self.error(f"count {v} is more than the limit of {limits.MAX_COUNT}")
        self.budget[0] += v
        if self.budget[0] > limits.MAX_TOTAL_COUNT:
            raise self.error(f"the counts of this file add up to more than {limits.MAX_TOTAL_COUNT:,}, the limit "
                             "for one product")
        return v

    def vector(self, n: int, what: str) -> tuple[float, ...]:
        """n numbers, written as a text "x y z" or as a list [x, y, z]."""
        if self.is_seq():
            items = [y.number() for y in self.seq()]
        else:
            v = self.value()
            if isinstance(v, bool) or v is None:
                raise self.error(f"expected {what} as {n} numbers, got {self._kind()}")
            if isinstance(v, (int, float)):
                items = [float(v)]
            else:
                items = []
                for tok in str(v).replace(",", " ").split():
                    try:
                        x = float(tok)
                    except ValueError:
                        raise self.error(f"{what}: {tok!r} is not a number") from None
                    if not math.isfinite(x):
                        raise self.error(f"{what}: {tok!r} is not a finite number")
                    items.append(x)
        if len(items) != n:
            raise self.error(f"expected {what} as {n} numbers, got {len(items)}")
        return tuple(items)

    def vector3(self, what: str) -> tuple[float, float, float]:
        x, y, z = self.vector(3, what)  # vector checks the length
        return x, y, z

    def quaternion(self) -> tuple[float, float, float, float]:
        q = self.vector(4, "a quaternion 'qx qy qz qw'")
        norm = math.sqrt(sum(x * x for x in q))
        if abs(norm - 1.0) > 1e-3:
            raise self.error(f"quaternion {' '.join(f'{x:g}' for x in q)} is not a unit quaternion "
                             f"(norm {norm:.4f}); write it as 'qx qy qz qw' with w last")
        return q  # type: ignore[return-value]


def check_keys(y: Y, fields: dict[str, Y], allowed: tuple[str, ...], required: tuple[str, ...] = ()) -> None:
    for key, v in fields.items():
        if key not in allowed:
            close = difflib.get_close_matches(key, allowed, n=1)
            hint = f"did you mean {close[0]!r}? " if close else ""
            raise LoadError(f"{v.path}: unknown key {key!r} ({hint}expected one of: {', '.join(allowed)})",
                            file=y.file, line=v.keyline)
    for key in required:
        if key not in fields:
            raise y.error(f"missing required key {key!r}")


def unknown(y: Y | Where, what: str, name: str, known) -> LoadError:
    """An 'unknown X' error at y (a node or a recorded position), with the closest known name."""
    known = sorted(known)
    close = difflib.get_close_matches(name, known, n=1)
    shown = ", ".join(known[:25]) + (", ..." if len(known) > 25 else "")
    msg = f"unknown {what} {name!r}"
    if close:
        msg += f"; did you mean {close[0]!r}?"
    return y.error(f"{msg} (known: {shown or 'none'})")


# ---------------------------------------------------------------------------------- reading
def compose_model(text: str, file: str = "<input>") -> tuple[Model, Where]:
    """The product file's model as written, before the cross-reference checks of
    :mod:`owlassembly.authoring.validate` (``read_model``/``parse_model`` in
    :mod:`owlassembly.authoring.reading` run both), and where its target is named."""
    try:
        if len(text) > limits.MAX_PRODUCT_BYTES:
            raise LoadError(f"the product file is larger than {limits.MAX_PRODUCT_BYTES // limits.MiB} MiB, "
                            "the limit for one product file", file=file)
        root = yaml.compose(text, Loader=_BoundedLoader)
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        raise LoadError(f"malformed YAML: {e.problem or e}", file=file,
                        line=mark.line + 1 if mark else None,
                        column=mark.column + 1 if mark else None) from None
    except yaml.YAMLError as e:
        raise LoadError(f"malformed YAML: {e}", file=file) from None
    except RecursionError:  # pragma: no cover - the loader bounds the depth first
        raise LoadError(f"malformed YAML: nested deeper than {limits.MAX_YAML_DEPTH} levels", file=file) from None
    return model_from_node(root, file)


def model_from_node(root, file: str = "<input>") -> tuple[Model, Where]:
    """:func:`compose_model` from a composed YAML node (``None`` for an empty file)."""
    if root is None:
        raise LoadError("empty product file", file=file)
    return _Reader(Y(root, "", file)).read()


class _Reader:
    def __init__(self, root: Y) -> None:
        self.root = root
        self.file = root.file
        #: connection types with one transform per copy: name -> the copies' names
        self.families: dict[str, list[str]] = {}

    # -- top level ------------------------------------------------------------------------
    def read(self) -> tuple[Model, Where]:
        top = self.root.map("a mapping with product, parts, connections, assemblages, target")
        check_keys(self.root, top, ("product", "affordance_types", "parts", "connections", "assemblages",
                                    "target", "scene"),
                   ("product", "parts", "connections", "assemblages", "target"))
        name, ns, prefix, onto, label, comment, version = self.product(top["product"])
        affordances: dict[str, AffordanceType] = {}
        if "affordance_types" in top:
            for aname, y in top["affordance_types"].map().items():
                self.define_affordance(affordances, aname, y, key_line=y.keyline)
        parts = self.parts(top["parts"], affordances)
        connections = self.connections(top["connections"])
        assemblages = self.assemblages(top["assemblages"])
        target_y = top["target"]
        target = target_y.name("target")
        scene = self.scene(top["scene"]) if "scene" in top else None
        model = Model(name, ns, prefix, onto, label, comment, version, affordances, parts, connections,
                      assemblages, target, scene, self.file, connection_families=self.families)
        return model, target_y.where

    def product(self, y: Y):
        f = y.map()
        check_keys(y, f, ("name", "namespace", "prefix", "ontology", "label", "comment", "version"),
                   ("name", "namespace", "prefix"))
        name = f["name"].text()
        ns = f["namespace"].text()
        if not _IRI.match(ns) or not ns.endswith(("#", "/")):
            raise f["namespace"].error(f"namespace {ns!r} must be an absolute IRI ending in '#' or '/'")
        if ns.startswith((PROJECT_ONTOLOGIES, "http://www.w3.org/")):
            raise f["namespace"].error(f"namespace {ns!r} is reserved; use the product's own namespace")
        prefix = f["prefix"].text()
        if not _PREFIX.match(prefix) or prefix in _RESERVED_PREFIXES:
            raise f["prefix"].error(f"prefix {prefix!r} must be a name (letters, digits, '_', '-') other than "
                                    f"{', '.join(sorted(_RESERVED_PREFIXES))}")
        onto = f["ontology"].text() if "ontology" in f else ns.rstrip("#/")
        if not _IRI.match(onto):
            raise f.get("ontology", y).error(f"ontology IRI {onto!r} is not an absolute IRI")
        label = f["label"].text() if "label" in f else None
        comment = f["comment"].text() if "comment" in f else None
        version = str(f["version"].value()) if "version" in f else None
        return name, ns, prefix, onto, label, comment, version

    # -- affordances ------------------------------------------------------------------------
    def grasp(self, y: Y) -> Grasp:
        f = y.map("a grasp specification {kind, force, opening}")
        check_keys(y, f, ("kind", "force", "opening", "contact", "pregrasp", "pose"), ("kind", "force", "opening"))
        kinds = []
        for k in f["kind"].seq_or_one():
            v = k.name("grasp kind")
            if v not in GRASP_TYPES:
                raise unknown(k, "grasp kind", v, GRASP_TYPES)
            if v not in kinds:
                kinds.append(v)
        return Grasp(tuple(kinds), f["force"].number(positive=True), f["opening"].number(positive=True),
                     f["contact"].vector(3, "a contact point 'x y z'") if "contact" in f else None,
                     f["pregrasp"].vector(7, "a pre-grasp pose 'x y z qx qy qz qw'") if "pregrasp" in f else None,
                     f["pose"].vector(7, "a grasp pose 'x y z qx qy qz qw'") if "pose" in f else None,
                     y.where)

    def define_affordance(self, table: dict[str, AffordanceType], name: str, y: Y, *, key_line: int | None,
                          fields: dict[str, Y] | None = None, name_y: Y | None = None) -> AffordanceType:
        if fields is None:
            fields = y.map("an affordance type {type, grasp, parent}")
            check_keys(y, fields, ("type", "grasp", "parent", "label", "comment"))
        if not _NAME.match(name):
            raise LoadError(f"{y.path}: affordance name {name!r} is not a valid name", file=self.file, line=key_line)
        if name in table:
            first = table[name].where
            raise LoadError(f"{(name_y or y).path}: duplicate affordance type {name!r} (first defined at "
                            f"{first.path}, line {first.line})", file=self.file, line=key_line)
        assembly, grasps = [], []
        if "type" in fields:
            for t in fields["type"].seq_or_one():
                v = t.name("affordance type")
                if v in ASSEMBLY_AFFORDANCE_TYPES:
                    local = ASSEMBLY_AFFORDANCE_TYPES[v]
                    if local not in assembly:
                        assembly.append(local)
                elif v in GRASP_TYPES:
                    if v not in grasps:
                        grasps.append(v)
                else:
                    known = [k for k in ASSEMBLY_AFFORDANCE_TYPES if not k.startswith(("Male", "Female"))
                             and not k.endswith("ingAffordance")] + list(GRASP_TYPES)
                    raise unknown(t, "affordance kind", v, known)
        grasp = self.grasp(fields["grasp"]) if "grasp" in fields else None
        if grasp is not None:
            for k in grasp.kinds:
                if k not in grasps:
                    grasps.append(k)
        parent = fields["parent"].name("parent affordance type") if "parent" in fields else None
        if not assembly and not grasps and parent is None:
            raise y.error(f"affordance {name!r} needs a type (e.g. SlideInAffordanceM), a grasp or a parent")
        a = AffordanceType(name, tuple(assembly), tuple(grasps), parent, grasp,
                           fields["label"].text() if "label" in fields else None,
                           fields["comment"].text() if "comment" in fields else None, y.where)
        a.parent_where = fields["parent"].where if "parent" in fields else None
        table[name] = a
        return a

    # -- parts ----------------------------------------------------------------------------
    def parts(self, y: Y, affordances: dict[str, AffordanceType]) -> dict[str, PartType]:
        out: dict[str, PartType] = {}
        pending: list[tuple[PartType, Y, str]] = []
        for pname, py in y.map("a mapping of part type names").items():
            if not _NAME.match(pname):
                raise LoadError(f"{py.path}: part type name {pname!r} is not a valid name", file=self.file,
                                line=py.keyline)
            f = py.map("a part type")
            check_keys(py, f, ("parent", "abstract", "graspable", "label", "comment", "colour", "cad",
                               "affordances"))
            parents = tuple(p.name("parent part type") for p in f["parent"].seq_or_one()) if "parent" in f \
                else ("MobilePart",)
            if len(set(parents)) != len(parents):
                raise f["parent"].error("a parent is listed twice")
            colour = None
            if "colour" in f:
                rgba = f["colour"].vector(4, "a colour 'r g b a'")
                if any(not 0.0 <= c <= 1.0 for c in rgba):
                    raise f["colour"].error("colour components must be between 0 and 1")
                colour = " ".join(number_text(c) for c in rgba)
            cad = f["cad"].text() if "cad" in f else None
            if cad is not None and not _IRI.match(cad):
                raise f["cad"].error(f"CAD model location {cad!r} must be an IRI such as package://pkg/mesh.stl")
            part = PartType(pname, parents, f["abstract"].flag() if "abstract" in f else False,
                            f["graspable"].flag() if "graspable" in f else True,
                            f["label"].text() if "label" in f else None,
                            f["comment"].text() if "comment" in f else None, colour, cad, [], py.where)
            part.parent_where = f["parent"].where if "parent" in f else py.where
            out[pname] = part
            for ay in (f["affordances"].seq("a list of affordances") if "affordances" in f else []):
                af = ay.map("an affordance {name, type, count, grasp}")
                check_keys(ay, af, ("name", "type", "count", "grasp", "parent", "label", "comment"), ("name",))
                aname = af["name"].name("affordance name")
                count = af["count"].count() if "count" in af else 1
                defining = any(k in af for k in ("type", "grasp", "parent", "label", "comment"))
                if defining:
                    sub = {k: v for k, v in af.items() if k not in ("name", "count")}
                    self.define_affordance(affordances, aname, ay, key_line=af["name"].line, fields=sub,
                                           name_y=af["name"])
                else:
                    pending.append((part, af["name"], aname))
                if any(o.affordance == aname for o in part.offers):
                    raise af["name"].error(f"part type {pname!r} lists affordance {aname!r} twice; use count")
                part.offers.append(Offer(aname, count, ay.where))
        for _part, ny, aname in pending:
            if aname not in affordances:
                raise unknown(ny, "affordance type", aname, affordances)
        return out

    # -- connections ------------------------------------------------------------------------
    def consumes(self, y: Y) -> list[Consume]:
        out: list[Consume] = []
        for cy in y.seq("a list of affordance types"):
            if cy.is_map():
                cf = cy.map()
                check_keys(cy, cf, ("type", "count"), ("type",))
                c = Consume(cf["type"].name("affordance type"), cf["count"].count() if "count" in cf else 1,
                            cf["type"].where)
            else:
                c = Consume(cy.name("affordance type"), 1, cy.where)
            if any(o.affordance == c.affordance for o in out):
                raise cy.error(f"affordance type {c.affordance!r} is listed twice; write {{type: {c.affordance}, "
                               "count: 2}")
            out.append(c)
        return out

    def connections(self, y: Y) -> dict[str, ConnectionType]:
        out: dict[str, ConnectionType] = {}
        for cname, cy in y.map("a mapping of connection type names").items():
            if not _NAME.match(cname):
                raise LoadError(f"{cy.path}: connection type name {cname!r} is not a valid name", file=self.file,
                                line=cy.keyline)
            f = cy.map("a connection type")
            check_keys(cy, f, ("kind", "holder", "consumes", "blocks", "transform", "transforms", "label",
                               "comment"), ("kind", "consumes"))
            if ("transform" in f) == ("transforms" in f):
                raise cy.error("a connection type needs 'transform' (where the parts go) or 'transforms' (a "
                               "list, one per copy of the assemblages that use it), exactly one of them")
            kind = f["kind"].text()
            if kind not in CONNECTION_KINDS:
                raise unknown(f["kind"], "connection kind", kind, CONNECTION_KINDS)
            consumes = self.consumes(f["consumes"])
            if not consumes:
                raise f["consumes"].error("a connection must consume at least one affordance")
            blocks = self.consumes(f["blocks"]) if "blocks" in f else []
            holder = f["holder"].flag() if "holder" in f else False
            label = f["label"].text() if "label" in f else None
            comment = f["comment"].text() if "comment" in f else None
            if "transform" in f:
                out[cname] = ConnectionType(cname, kind, holder, consumes, blocks, self.transform(f["transform"]),
                                            label, comment, cy.where)
                continue
            items = f["transforms"].seq("a list of transforms, one per copy")
            if not items:
                raise f["transforms"].error("'transforms' lists no transform")
            f["transforms"].count_of(len(items))
            names = []
            for i, ty in enumerate(items, 1):
                name = f"{cname}{i}"
                if name in out:
                    raise ty.error(f"connection type {name!r} (copy {i} of {cname!r}) is already defined")
                out[name] = ConnectionType(name, kind, holder, consumes, blocks, self.transform(ty),
                                           f"{label} ({i})" if label else None,
                                           comment or f"Copy {i} of {cname} (one per transform in the product "
                                                       "file).", cy.where, family=(cname, i))
                names.append(name)
            self.families[cname] = names
        return out

    def transform(self, ty: Y) -> Transform:
        tf = ty.map("a transform {reference, translation, quaternion}")
        check_keys(ty, tf, ("reference", "translation", "quaternion"), ("reference",))
        return Transform(tf["reference"].name("reference part type"),
                         tf["translation"].vector3("a translation 'x y z'") if "translation" in tf
                         else (0.0, 0.0, 0.0),
                         tf["quaternion"].quaternion() if "quaternion" in tf else (0.0, 0.0, 0.0, 1.0),
                         tf["reference"].where)

    # -- assemblages ------------------------------------------------------------------------
    def assemblages(self, y: Y) -> dict[str, AssemblageType]:
        out: dict[str, AssemblageType] = {}
        for aname, ay in y.map("a mapping of assemblage type names").items():
            if not _NAME.match(aname):
                raise LoadError(f"{ay.path}: assemblage type name {aname!r} is not a valid name", file=self.file,
                                line=ay.keyline)
            f = ay.map("an assemblage type")
            check_keys(ay, f, ("connection", "extends", "repeat", "count", "parts", "requires", "parents",
                               "label", "comment"))
            repeat = None
            if "repeat" in f:
                for k in ("connection", "extends", "parts", "requires"):
                    if k in f:
                        raise f[k].error(f"an assemblage with 'repeat' takes its {k} from the repeated "
                                         "assemblage type; remove it")
                if "count" not in f:
                    raise f["repeat"].error("'repeat' needs a 'count' (how many copies, the last one is "
                                            f"{aname!r} itself)")
                repeat = (f["repeat"].name("assemblage type"), f["count"].count(), f["repeat"].where)
                out[aname] = AssemblageType(
                    aname, None, None, None, [], self.names(f["parents"], "assemblage type") if "parents" in f
                    else [], f["label"].text() if "label" in f else None,
                    f["comment"].text() if "comment" in f else None, ay.where, repeat=repeat)
                continue
            if "count" in f:
                raise f["count"].error("'count' on an assemblage type goes with 'repeat: OTHER' (this type is "
                                       "the last of count copies of OTHER); to require several copies of a "
                                       "sub-assemblage, write requires: [{type: X, count: n}]")
            if ("connection" in f) == ("extends" in f):
                raise ay.error("an assemblage type needs either 'connection' or 'extends' (not both), or "
                               "'repeat' and 'count'")
            if "extends" in f and "requires" in f:
                raise f["requires"].error("an extending assemblage inherits its connection and requirements; "
                                          "add parents or define a new assemblage type instead")
            parts: list[PartRef] | None = None
            if "parts" in f:
                parts = []
                for py in f["parts"].seq("a list of part types"):
                    if py.is_map():
                        pf = py.map()
                        check_keys(py, pf, ("type", "count"), ("type",))
                        ref = PartRef(pf["type"].name("part type"), pf["count"].count() if "count" in pf else 1,
                                      pf["type"].where)
                    else:
                        ref = PartRef(py.name("part type"), 1, py.where)
                    prev = next((r for r in parts if r.part == ref.part), None)
                    if prev is not None:
                        prev.count += ref.count
                    else:
                        parts.append(ref)
                if not parts:
                    raise f["parts"].error("the list of parts is empty")
            counts: dict[str, int] = {}
            out[aname] = AssemblageType(
                aname, f["connection"].name("connection type") if "connection" in f else None,
                f["extends"].name("assemblage type") if "extends" in f else None, parts,
                self.names(f["requires"], "assemblage type", counts) if "requires" in f else [],
                self.names(f["parents"], "assemblage type") if "parents" in f else [],
                f["label"].text() if "label" in f else None, f["comment"].text() if "comment" in f else None,
                ay.where)
            a = out[aname]
            a.connection_where = f["connection"].where if "connection" in f else None
            a.extends_where = f["extends"].where if "extends" in f else None
            a.counts = counts
        return out

    def names(self, y: Y, what: str, counts: dict[str, int] | None = None) -> list[tuple[str, Where]]:
        """A list of names (or one name); with ``counts``, an entry may be ``{type: X, count: n}``."""
        out: list[tuple[str, Where]] = []
        for ny in y.seq_or_one():
            if counts is not None and ny.is_map():
                nf = ny.map()
                check_keys(ny, nf, ("type", "count"), ("type",))
                n = nf["type"].name(what)
                k = nf["count"].count() if "count" in nf else 1
                if k > 1:
                    counts[n] = k
                ny = nf["type"]
            else:
                n = ny.name(what)
            if any(n == m for m, _ in out):
                raise ny.error(f"{what} {n!r} is listed twice")
            out.append((n, ny.where))
        return out

    # -- scene ----------------------------------------------------------------------------
    def pose(self, y: Y) -> Pose:
        if not y.is_map():
            xyz = y.vector(3, "a position 'x y z'")
            return Pose(xyz, (0.0, 0.0, 0.0, 1.0), None, y.where)  # type: ignore[arg-type]
        f = y.map()
        check_keys(y, f, ("translation", "quaternion", "relative_to"), ("translation",))
        return Pose(f["translation"].vector(3, "a translation 'x y z'"),  # type: ignore[arg-type]
                    f["quaternion"].quaternion() if "quaternion" in f else (0.0, 0.0, 0.0, 1.0),
                    f["relative_to"].name("scene part") if "relative_to" in f else None,
                    f["relative_to"].where if "relative_to" in f else y.where)

    def scene(self, y: Y) -> Scene:
        f = y.map("a scene {parts, connections, assemblages}")
        check_keys(y, f, ("parts", "connections", "assemblages"), ("parts",))
        #: a counted entry's name -> its count (``Bolt: {count: 5}`` makes Bolt_1 ... Bolt_5)
        counted: dict[str, int] = {}

        def check_name(name: str, ny: Y) -> None:
            if not _NAME.match(name):
                raise LoadError(f"{ny.path}: individual name {name!r} is not a valid name", file=self.file,
                                line=ny.keyline)

        def copies(name: str, ny: Y, fm: dict[str, Y]) -> list[tuple[str, int]]:
            """(individual name, copy number, 0 for an entry without count) of one scene entry."""
            if "count" not in fm:
                return [(name, 0)]
            n = fm["count"].count()
            counted[name] = n
            return [(f"{name}_{i}", i) for i in range(1, n + 1)]

        def of_copy(ref: str, ry: Y, i: int, n: int, what: str) -> str:
            """A reference inside copy i of a counted entry: the name of a counted entry of the same
            count means its copy i."""
            if ref not in counted:
                return ref
            if i == 0 or counted[ref] != n:
                raise ry.error(f"{what} {ref!r} is a counted entry ({counted[ref]} copies {ref}_1 ...); name one "
                               f"copy ({ref}_1), or give this entry the same count ({counted[ref]}) to take copy i "
                               "in copy i")
            return f"{ref}_{i}"

        def add(table: dict, name: str, item: object, ny: Y, i: int, base: str) -> None:
            if name in table:
                what = f" (copy {i} of {base!r})" if i else " (a copy of a counted entry)"
                raise ny.error(f"{name!r}{what} is already defined")
            table[name] = item

        parts: dict[str, ScenePart] = {}
        for pname, py in f["parts"].map("a mapping of scene part names").items():
            check_name(pname, py)
            pf = py.map("a scene part {type, pose}")
            check_keys(py, pf, ("type", "pose", "poses", "label", "count"), ("type",))
            made = copies(pname, py, pf)
            poses: list[Pose | None]
            if "poses" in pf:
                if "pose" in pf:
                    raise pf["poses"].error("give 'pose' (one for every copy) or 'poses' (one per copy), not both")
                if "count" not in pf:
                    raise pf["poses"].error("'poses' (one pose per copy) goes with 'count'; one part has 'pose'")
                items = pf["poses"].seq()
                if len(items) != len(made):
                    raise pf["poses"].error(f"{len(items)} poses for {len(made)} copies; give one pose per copy")
                poses = [self.pose(x) for x in items]
            else:
                poses = [self.pose(pf["pose"]) if "pose" in pf else None] * len(made)
            for (name, i), pose in zip(made, poses, strict=True):
                label = (f"{pf['label'].text()} {i}" if i else pf["label"].text()) if "label" in pf else None
                sp = ScenePart(name, pf["type"].name("part type"), pose, label, py.where)
                sp.type_where = pf["type"].where
                add(parts, name, sp, py, i, pname)
        conns: dict[str, SceneConnection] = {}
        for cname, cy in (f["connections"].map().items() if "connections" in f else ()):
            check_name(cname, cy)
            cf = cy.map("a scene connection {type, parts}")
            check_keys(cy, cf, ("type", "parts", "count"), ("type", "parts"))
            made = copies(cname, cy, cf)
            listed = self.names(cf["parts"], "scene part")
            ctype = cf["type"].name("connection type")
            family = self.families.get(ctype)
            if family is not None and "count" not in cf:
                raise cf["type"].error(f"connection type {ctype!r} has one transform per copy; name one of "
                                       f"{', '.join(family[:3])}{' ...' if len(family) > 3 else ''}, or give "
                                       f"this entry a count (copy i is then of type {ctype}i)")
            if family is not None and len(family) < len(made):
                raise cf["type"].error(f"connection type {ctype!r} has {len(family)} transforms ({ctype}1 ...), one "
                                       f"per copy, but this entry has {len(made)} copies")
            for name, i in made:
                ps = [(of_copy(n, cf["parts"], i, len(made), "scene part"), w) for n, w in listed]
                sc = SceneConnection(name, family[i - 1] if family else ctype, ps, cy.where)
                sc.type_where = cf["type"].where
                add(conns, name, sc, cy, i, cname)
        assems: dict[str, SceneAssemblage] = {}
        for aname, ay in (f["assemblages"].map().items() if "assemblages" in f else ()):
            check_name(aname, ay)
            af = ay.map("a scene assemblage {type, connection, established}")
            check_keys(ay, af, ("type", "connection", "established", "count"), ("type", "connection"))
            made = copies(aname, ay, af)
            conn = af["connection"].name("scene connection")
            for name, i in made:
                sa = SceneAssemblage(name, af["type"].name("assemblage type"),
                                     of_copy(conn, af["connection"], i, len(made), "scene connection"),
                                     af["established"].flag() if "established" in af else True, ay.where)
                sa.type_where, sa.connection_where = af["type"].where, af["connection"].where
                add(assems, name, sa, ay, i, aname)
        return Scene(parts, conns, assems, y.where)


def number_text(x: float) -> str:
    """Canonical text of a number (deterministic, round-trips)."""
    x = float(x)
    if x == 0.0:
        return "0.0"
    return repr(x)
