"""The assembly vocabulary the planner's assembly layer reads: KnowRob's (paper era) or the
project's own. Nothing else in the engine names these IRIs."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

from .. import vocab as V

if TYPE_CHECKING:
    from ..kb import KnowledgeBase


@dataclass(frozen=True)
class AssemblyVocabulary:
    Assemblage: str
    AssemblyConnection: str
    FixedPart: str
    MechanicalPart: str
    AtomicPart: str
    GraspingAffordance: str
    hasAffordance: str
    needsAffordance: str
    consumesAffordance: str
    blocksAffordance: str
    usesConnection: str
    hasPart: str
    linksAssemblage: str
    linkedByAssemblage: str
    assemblageEstablished: str
    graspAt: str
    usesTransform: str
    relativeTo: str
    translation: str
    quaternion: str
    GraspingConnection: str
    hasPose: str                 # object -> its current pose (a transform, optionally relativeTo)


KNOWROB = AssemblyVocabulary(
    Assemblage=V.KA + "Assemblage", AssemblyConnection=V.KA + "AssemblyConnection",
    FixedPart=V.KA + "FixedPart", MechanicalPart=V.KA + "MechanicalPart", AtomicPart=V.KA + "AtomicPart",
    GraspingAffordance=V.KA + "GraspingAffordance", hasAffordance=V.KA + "hasAffordance",
    needsAffordance=V.KA + "needsAffordance", consumesAffordance=V.KA + "consumesAffordance",
    blocksAffordance=V.KA + "blocksAffordance", usesConnection=V.KA + "usesConnection",
    hasPart=V.KA + "hasPart", linksAssemblage=V.KA + "linksAssemblage",
    linkedByAssemblage=V.KA + "linkedByAssemblage", assemblageEstablished=V.KA + "assemblageEstablished",
    graspAt=V.KA + "graspAt", usesTransform=V.KA + "usesTransform", relativeTo=V.KR + "relativeTo",
    translation=V.KR + "translation", quaternion=V.KR + "quaternion",
    GraspingConnection=V.KA + "GraspingConnection", hasPose=V.PS + "hasTransform",
)

OA = V.OA
OWLASSEMBLY = AssemblyVocabulary(
    Assemblage=OA.Assemblage, AssemblyConnection=OA.AssemblyConnection, FixedPart=OA.FixedPart,
    MechanicalPart=OA.MechanicalPart, AtomicPart=OA.AtomicPart,
    GraspingAffordance=OA.GraspingAffordance, hasAffordance=OA.hasAffordance,
    needsAffordance=OA.needsAffordance, consumesAffordance=OA.consumesAffordance,
    blocksAffordance=OA.blocksAffordance, usesConnection=OA.usesConnection,
    hasPart=OA.hasAtomicPart, linksAssemblage=OA.linksAssemblage,
    linkedByAssemblage=OA.linkedByAssemblage, assemblageEstablished=OA.assemblageEstablished,
    graspAt=OA.graspAt, usesTransform=OA.usesTransform, relativeTo=OA.relativeTo,
    translation=OA.translation, quaternion=OA.quaternion,
    GraspingConnection=OA.GraspingConnection, hasPose=OA.hasPose,
)


def detect(kb: KnowledgeBase) -> AssemblyVocabulary:
    """The vocabulary a loaded knowledge base uses (the project's own wins when both are present)."""
    if kb.terms.find_iri(OWLASSEMBLY.usesConnection) is not None and \
            any(True for _ in kb.store.match(kb.terms.find_iri(OWLASSEMBLY.usesConnection), None, None)):
        return OWLASSEMBLY
    return KNOWROB
