"""Repeated sub-assemblies: ``requires: [{type: X, count: n}]`` and ``repeat: X, count: n``.

The planner tells same-type parts apart by the assemblage *classes* that hold them: two
``linksAssemblage some X`` restrictions on different assemblages may be met by one individual of
``X``, so n legs need n assemblage classes, each with its own chain of sub-assemblages (a leg slid
in, then fixed). This pass writes those copies before the model is checked and compiled:

* ``requires: [{type: X, count: n}]`` requires n fresh copies ``X1`` ... ``Xn`` of X, each with
  fresh copies of everything X requires (recursively);
* ``A: {repeat: X, count: n}`` makes A the last of n copies of X: A has X's connection and parts
  and requires n - 1 fresh copies of X plus fresh copies of what X requires.

Copies are numbered per type in file order, skipping names already taken; copy k of X requires
copy k of what X requires (``LegFixed2`` requires ``LegInserted2``, the repeat's own type the last
ones). At most :data:`owlassembly.limits.MAX_ASSEMBLAGE_COPIES` copies are made for one product.

A connection type with one transform per copy (``transforms: [...]``, written as types N1 ... Nn
by the reader) is then bound: copy k of an assemblage type uses Nk, the repeat's own type (the last
copy) Nn, an assemblage type that is not a copy N1 (:func:`bind_connection_copies`).
"""

from __future__ import annotations

import dataclasses

from .. import limits
from .schema import AssemblageType, Model, Where, unknown


def expand_counts(m: Model) -> None:
    """Replace counted requirements and ``repeat`` by numbered copies of assemblage types (in place)."""
    if not any(a.counts or a.repeat for a in m.assemblages.values()):
        return
    taken = set(m.parts) | set(m.affordances) | set(m.connections) | set(m.assemblages)
    if m.scene is not None:
        taken |= set(m.scene.parts) | set(m.scene.connections) | set(m.scene.assemblages)
    numbers: dict[str, int] = {}
    made: list[AssemblageType] = []
    state = {"copies": 0}
    done: set[str] = set()

    def fresh_name(base: str) -> tuple[str, int]:
        i = numbers.get(base, 0)
        while True:
            i += 1
            name = f"{base}{i}"
            if name not in taken:
                numbers[base] = i
                taken.add(name)
                return name, i

    def check(name: str, where: Where) -> AssemblageType:
        if name not in m.assemblages:
            raise unknown(where, "assemblage type", name, m.assemblages)
        return m.assemblages[name]

    def copy(name: str, where: Where, stack: tuple[str, ...]) -> str:
        """A fresh copy of assemblage type ``name`` (already expanded) and of what it requires."""
        src = check(name, where)
        if name in stack:
            raise where.error("requires-cycle between assemblages: " + " → ".join((*stack[stack.index(name):], name)))
        expand(name, where, stack)
        state["copies"] += 1
        if state["copies"] > limits.MAX_ASSEMBLAGE_COPIES:
            raise where.error(f"the counts make more than {limits.MAX_ASSEMBLAGE_COPIES:,} copies of assemblage "
                              "types, the limit for one product; lower the counts")
        new, i = fresh_name(name)
        requires = [(copy(r, w, (*stack, name)), w) for r, w in src.requires]
        base = src.copy_of[0] if src.copy_of else name
        made.append(dataclasses.replace(
            src, name=new, requires=requires, parents=list(src.parents), counts={}, repeat=None,
            label=f"{src.label} ({i})" if src.label else None,
            comment=src.comment or f"Copy {i} of {base} (written by a count in the product file).",
            copy_of=(base, i), copy_number=i))
        return new

    def expand(name: str, where: Where, stack: tuple[str, ...] = ()) -> None:
        """Expand the counts and the repeat of assemblage type ``name`` (once)."""
        if name in done:
            return
        a = check(name, where)
        if name in stack:
            raise where.error("requires-cycle between assemblages: " + " → ".join((*stack[stack.index(name):], name)))
        stack = (*stack, name)
        if a.repeat is not None:
            x, n, w = a.repeat
            src = check(x, w)
            expand(x, w, stack)
            if src.extends is not None:
                raise w.error(f"cannot repeat {x!r}: it extends {src.extends!r}; repeat an assemblage type with "
                              "a connection")
            # the n - 1 copies first, so that copy k of X requires copy k of what X requires
            copies = [(copy(x, w, stack), w) for _ in range(n - 1)]
            requires = [(copy(r, rw, stack), rw) for r, rw in src.requires]
            a.connection, a.connection_where = src.connection, src.connection_where or w
            a.parts = [dataclasses.replace(p) for p in src.parts] if src.parts is not None else None
            a.requires = requires + copies
            a.repeat = None
            a.copy_number = n
        if a.counts:
            requires = []
            for r, w in a.requires:
                k = a.counts.get(r, 1)
                if k == 1:
                    requires.append((r, w))
                else:
                    requires += [(copy(r, w, stack), w) for _ in range(k)]
            a.requires = requires
            a.counts = {}
        done.add(name)

    for a in list(m.assemblages.values()):
        expand(a.name, a.where)
    # the copies follow the type they were copied from (deterministic output in file order)
    out: dict[str, AssemblageType] = {}
    by_base: dict[str, list[AssemblageType]] = {}
    for c in made:
        by_base.setdefault(c.copy_of[0] if c.copy_of else c.name, []).append(c)
    for name, a in m.assemblages.items():
        for c in sorted(by_base.get(name, []), key=lambda c: c.copy_of[1] if c.copy_of else 0):
            out[c.name] = c
        out[name] = a
    m.assemblages = out


def bind_connection_copies(m: Model) -> None:
    """Point each assemblage type that names a connection type with one transform per copy
    (``transforms:``) at its copy: copy k at Nk, the last copy of a repeat at Nn, others at N1."""
    for a in m.assemblages.values():
        family = m.connection_families.get(a.connection or "")
        if family is None:
            continue
        k = a.copy_number or 1
        if k > len(family):
            where = a.connection_where or a.where
            raise where.error(f"connection type {a.connection!r} has {len(family)} transforms, one per copy, but "
                              f"assemblage type {a.name!r} is copy {k}; give {a.connection!r} at least {k} "
                              "transforms")
        a.connection = family[k - 1]


__all__ = ["bind_connection_copies", "expand_counts"]
