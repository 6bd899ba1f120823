"""The triple store: int-encoded triples with spo / pos / osp indexes, transactions and a change log.

Enumeration order is insertion order everywhere (dicts used as ordered sets), so the same inputs
always enumerate the same candidates in the same order.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from enum import Enum

Triple = tuple[int, int, int]
_EMPTY: dict = {}


def _keys_after(d: dict, key) -> list:
    it = iter(d)
    for k in it:
        if k == key:
            break
    return list(it)


class Op(Enum):
    ASSERT = "+"
    RETRACT = "-"


@dataclass(frozen=True, slots=True)
class Change:
    op: Op
    triple: Triple
    version: int


class TripleStore:
    """An indexed set of (s, p, o) int triples.

    ``version`` increases with every change; caches of ABox-dependent results key on it.
    Changes made inside :meth:`transaction` are logged and undone together if the block raises.
    """

    __slots__ = (
        "_log",
        "_osp",
        "_pos",
        "_positions",
        "_size",
        "_spo",
        "_tx_depth",
        "epoch",
        "node_version",
        "removals",
        "version",
    )

    def __init__(self) -> None:
        self._spo: dict[int, dict[int, dict[int, None]]] = {}
        self._pos: dict[int, dict[int, dict[int, None]]] = {}
        self._osp: dict[int, dict[int, dict[int, None]]] = {}
        self._size = 0
        self.version = 0
        self._log: list[Change] = []
        self._tx_depth = 0
        # version of a RETRACT made in a transaction -> where its keys sat, so that a rollback
        # puts them back in place (enumeration order is part of the contract)
        self._positions: dict[int, list] = {}
        #: per term: how often a triple with it as subject or object was added or removed (caches
        #: of results that depend on one node's triples only stay valid while this is unchanged)
        self.node_version: dict[int, int] = {}
        #: bumped by bulk changes that do not count node versions: every node-keyed cache is stale
        self.epoch = 0
        #: triples removed so far (a result that only additions cannot change stays valid while
        #: this and ``epoch`` are unchanged)
        self.removals = 0

    def __len__(self) -> int:
        return self._size

    def __contains__(self, triple: Triple) -> bool:
        s, p, o = triple
        return o in self._spo.get(s, _EMPTY).get(p, _EMPTY)

    # -- changes -----------------------------------------------------------------------------
    def add(self, s: int, p: int, o: int) -> bool:
        ps = self._spo.setdefault(s, {})
        os_ = ps.get(p)
        if os_ is None:
            os_ = ps[p] = {}
        elif o in os_:
            return False
        os_[o] = None
        self._pos.setdefault(p, {}).setdefault(o, {})[s] = None
        self._osp.setdefault(o, {}).setdefault(s, {})[p] = None
        self._size += 1
        self.version += 1
        nv = self.node_version
        nv[s] = nv.get(s, 0) + 1
        nv[o] = nv.get(o, 0) + 1
        if self._tx_depth:
            self._log.append(Change(Op.ASSERT, (s, p, o), self.version))
        return True

    def remove(self, s: int, p: int, o: int) -> bool:
        os_ = self._spo.get(s, _EMPTY).get(p)
        if os_ is None or o not in os_:
            return False
        if self._tx_depth:
            positions = self._record_positions(s, p, o)
        self.removals += 1
        nv = self.node_version
        nv[s] = nv.get(s, 0) + 1
        nv[o] = nv.get(o, 0) + 1
        del os_[o]
        if not os_:
            del self._spo[s][p]
            if not self._spo[s]:
                del self._spo[s]
        ss = self._pos[p][o]
        del ss[s]
        if not ss:
            del self._pos[p][o]
            if not self._pos[p]:
                del self._pos[p]
        pp = self._osp[o][s]
        del pp[p]
        if not pp:
            del self._osp[o][s]
            if not self._osp[o]:
                del self._osp[o]
        self._size -= 1
        self.version += 1
        if self._tx_depth:
            self._log.append(Change(Op.RETRACT, (s, p, o), self.version))
            self._positions[self.version] = positions
        return True

    def _record_positions(self, s: int, p: int, o: int) -> list:
        """For each index level that loses a key when (s, p, o) goes: (path, key, keys after it)."""
        out: list[tuple[tuple[int, ...], int, list]] = []
        for idx, (a, b, c) in enumerate(((s, p, o), (p, o, s), (o, s, p))):
            top = (self._spo, self._pos, self._osp)[idx]
            mid = top[a]
            inner = mid[b]
            out.append(((idx, a, b), c, _keys_after(inner, c)))
            if len(inner) == 1:
                out.append(((idx, a), b, _keys_after(mid, b)))
                if len(mid) == 1:
                    out.append(((idx,), a, _keys_after(top, a)))
        return out

    def _restore_positions(self, positions: list) -> None:
        for path, _key, after in positions:
            d: dict = (self._spo, self._pos, self._osp)[path[0]]
            for k in path[1:]:
                d = d[k]
            for k in after:  # move the keys that followed the restored one back behind it
                d[k] = d.pop(k)

    def add_many(self, triples) -> int:
        n = 0
        for s, p, o in triples:
            n += self.add(s, p, o)
        return n

    def add_bulk(self, triples) -> int:
        """Add many triples as one all-or-nothing unit; returns how many were new.

        Inside a transaction this is :meth:`add_many` (logged, undone with the transaction).
        Outside one it is the same additions in the same order (same index order, same version
        count), but the undo record is a compact int array instead of the change log: if the
        iterable raises, the triples added so far are removed again and the error propagates.
        Meant for bulk data such as benchmark distractors (millions of triples).
        """
        if self._tx_depth:
            return self.add_many(triples)
        from array import array
        done = array("q")
        push = done.extend
        spo, pos, osp = self._spo, self._pos, self._osp
        n = 0
        try:
            for s, p, o in triples:
                ps = spo.get(s)
                if ps is None:
                    ps = spo[s] = {}
                os_ = ps.get(p)
                if os_ is None:
                    os_ = ps[p] = {}
                elif o in os_:
                    continue
                os_[o] = None
                d = pos.get(p)
                if d is None:
                    d = pos[p] = {}
                e = d.get(o)
                if e is None:
                    d[o] = {s: None}
                else:
                    e[s] = None
                d = osp.get(o)
                if d is None:
                    d = osp[o] = {}
                e = d.get(s)
                if e is None:
                    d[s] = {p: None}
                else:
                    e[p] = None
                push((s, p, o))
                n += 1
        except BaseException:
            self._size += n
            self.version += n
            for i in range(len(done) - 3, -1, -3):
                self.remove(done[i], done[i + 1], done[i + 2])
            raise
        self._size += n
        self.version += n
        self.epoch += 1
        return n

    @contextmanager
    def transaction(self) -> Iterator[list[Change]]:
        """Group changes; yields the list that collects this transaction's changes.

        On an exception every change of the block is undone (in reverse order) and the error
        propagates: the store is left as it was.
        """
        start = len(self._log)
        self._tx_depth += 1
        changes: list[Change] = []
        try:
            yield changes
        except BaseException:
            self._tx_depth -= 1
            undo = self._log[start:]
            del self._log[start:]
            depth, self._tx_depth = self._tx_depth, 0
            for ch in reversed(undo):
                if ch.op is Op.ASSERT:
                    self.remove(*ch.triple)
                else:
                    self.add(*ch.triple)
                    self._restore_positions(self._positions.pop(ch.version, []))
            self._tx_depth = depth
            if not depth:
                self._positions.clear()
            raise
        else:
            self._tx_depth -= 1
            changes.extend(self._log[start:])
            if not self._tx_depth:
                del self._log[start:]
                self._positions.clear()

    # -- reads -------------------------------------------------------------------------------
    def objects(self, s: int, p: int):
        """Objects of (s, p, *) in insertion order (a live view: copy before changing the store)."""
        return self._spo.get(s, _EMPTY).get(p, _EMPTY).keys()

    def subjects(self, p: int, o: int):
        return self._pos.get(p, _EMPTY).get(o, _EMPTY).keys()

    def predicates(self, s: int, o: int):
        return self._osp.get(o, _EMPTY).get(s, _EMPTY).keys()

    def first_object(self, s: int, p: int) -> int | None:
        for o in self._spo.get(s, _EMPTY).get(p, _EMPTY):
            return o
        return None

    def properties_of(self, s: int):
        return self._spo.get(s, _EMPTY).keys()

    def incoming(self, o: int) -> Iterator[tuple[int, int]]:
        """(s, p) pairs of triples with object o."""
        for s, ps in self._osp.get(o, _EMPTY).items():
            for p in ps:
                yield s, p

    def subjects_of_property(self, p: int) -> Iterator[int]:
        seen: dict[int, None] = {}
        for ss in self._pos.get(p, _EMPTY).values():
            for s in ss:
                if s not in seen:
                    seen[s] = None
                    yield s

    def match(self, s: int | None = None, p: int | None = None, o: int | None = None) -> Iterator[Triple]:
        """Triples matching a pattern; ``None`` is a wildcard."""
        if s is not None:
            ps = self._spo.get(s, _EMPTY)
            if p is not None:
                os_ = ps.get(p, _EMPTY)
                if o is not None:
                    if o in os_:
                        yield (s, p, o)
                else:
                    for o2 in os_:
                        yield (s, p, o2)
            elif o is not None:
                for p2 in self._osp.get(o, _EMPTY).get(s, _EMPTY):
                    yield (s, p2, o)
            else:
                for p2, os_ in ps.items():
                    for o2 in os_:
                        yield (s, p2, o2)
        elif p is not None:
            po = self._pos.get(p, _EMPTY)
            if o is not None:
                for s2 in po.get(o, _EMPTY):
                    yield (s2, p, o)
            else:
                for o2, ss in po.items():
                    for s2 in ss:
                        yield (s2, p, o2)
        elif o is not None:
            for s2, ps in self._osp.get(o, _EMPTY).items():
                for p2 in ps:
                    yield (s2, p2, o)
        else:
            for s2, ps in self._spo.items():
                for p2, os_ in ps.items():
                    for o2 in os_:
                        yield (s2, p2, o2)
