"""The triple store: int-encoded triples with spo / pos / osp indexes, transactions and a change log.

Enumeration order is insertion order everywhere (dicts used as ordered sets), so the same inputs
always enumerate the same candidates in the same order.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from enum import Enum
from typing import Any, cast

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
        "_base",
        "_log",
        "_moved",
        "_moved1",
        "_osp",
        "_pos",
        "_positions",
        "_promoted",
        "_rc",
        "_size",
        "_spo",
        "_tx_depth",
        "epoch",
        "node_version",
        "removals",
        "version",
    )

    # the layered state (set by _compact; read by _LayeredStore only)
    _promoted: tuple[set[tuple[int, int]], set[tuple[int, int]], set[tuple[int, int]]]
    _moved: tuple[set[tuple[int, int]], set[tuple[int, int]], set[tuple[int, int]]]
    _moved1: set[int]
    _rc: tuple[dict, dict, dict]

    #: ``add_bulk`` outside a transaction with at least this many triples compacts the store into
    #: array-backed indexes (:class:`_Base`); smaller bulks go into the dicts
    COMPACT_MIN = 100_000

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
        self._positions: dict[int, Any] = {}
        #: per term: how often a triple with it as subject or object was added or removed (caches
        #: of results that depend on one node's triples only stay valid while this is unchanged)
        self.node_version: dict[int, int] = {}
        #: bumped by bulk changes that do not count node versions: every node-keyed cache is stale
        self.epoch = 0
        #: triples removed so far (a result that only additions cannot change stays valid while
        #: this and ``epoch`` are unchanged)
        self.removals = 0
        self._base: _Base | None = None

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

    def _undo_retract(self, triple: Triple, positions) -> None:
        self.add(*triple)
        self._restore_positions(positions)

    def add_many(self, triples) -> int:
        n = 0
        for s, p, o in triples:
            n += self.add(s, p, o)
        return n

    def add_bulk(self, triples, *, compact: bool | None = None) -> int:
        """Add many triples as one all-or-nothing unit; returns how many were new.

        Inside a transaction this is :meth:`add_many` (logged, undone with the transaction).
        Outside one the triples are first collected (if the iterable raises, nothing has been
        added and the error propagates), then added in order: the result is the same as adding
        them one by one (same enumeration order everywhere, same version count; ``epoch`` is
        bumped instead of node versions). With ``compact`` (default: at least
        :attr:`COMPACT_MIN` triples, numpy available) the whole store is rebuilt as array-backed
        indexes (:class:`_Base`, about 40 bytes a triple instead of about 700) with the dicts as
        a delta for later changes. Meant for bulk data such as benchmark distractors.

        ``triples`` may also be a flat ``array.array`` of ints (s, p, o, s, p, o, ...), which a
        compacting call empties (it is consumed), or a numpy integer array of shape (n, 3): the
        cheapest forms for millions of triples.
        """
        from array import array
        np = _np()
        if np is not None and isinstance(triples, np.ndarray):
            if triples.ndim != 2 or triples.shape[1] != 3 or triples.dtype.kind not in "iu":
                raise ValueError("add_bulk wants an (n, 3) integer array")
            nd = np.ascontiguousarray(triples).reshape(-1)
            if self._tx_depth or compact is False or (compact is None and len(triples) < self.COMPACT_MIN):
                triples = array("q", nd.tolist())
            else:
                triples = nd
        flat = type(triples) is array or (np is not None and isinstance(triples, np.ndarray))
        if flat and len(triples) % 3:
            raise ValueError("add_bulk wants (s, p, o) triples")
        if self._tx_depth:
            if flat:
                it = iter(triples)
                triples = zip(it, it, it, strict=False)
            return self.add_many(triples)
        if flat:
            buf = triples
        else:
            buf = array("q")
            push = buf.extend
            for t in triples:
                if len(t) != 3:
                    raise ValueError("add_bulk wants (s, p, o) triples")
                push(t)
        if compact is None:
            compact = len(buf) >= 3 * self.COMPACT_MIN
        if compact and np is not None and buf.itemsize in (4, 8):
            view = np.frombuffer(buf, dtype=np.int64 if buf.itemsize == 8 else np.int32)
            ok = not len(view) or (int(view.min()) >= 0 and int(view.max()) < 2 ** 31 - 1)
            del view
            if ok:
                return self._compact(buf)
        layered = cast("_LayeredStore", self) if self._base is not None else None
        spo, pos, osp = self._spo, self._pos, self._osp
        n = 0
        it = iter(buf)
        for s, p, o in zip(it, it, it, strict=False):
            if layered is not None:
                if (s, p, o) in self:
                    continue
                layered._promote(0, s, p)
                layered._promote(1, p, o)
                layered._promote(2, o, s)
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
            n += 1
        self._size += n
        self.version += n
        self.epoch += 1
        return n

    def add_flat(self, flat) -> int:
        """:meth:`add` of every triple of a flat sequence (s, p, o, s, p, o, ...), outside a
        transaction, with :meth:`add`'s effects (version, node versions); returns how many were
        new. One loop instead of a call per triple (loading a cached closure)."""
        if self._tx_depth or self._base is not None:
            it = iter(flat)
            return sum(self.add(s, p, o) for s, p, o in zip(it, it, it, strict=False))
        spo, pos, osp, nv = self._spo, self._pos, self._osp, self.node_version
        n = 0
        it = iter(flat)
        for s, p, o in zip(it, it, it, strict=False):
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
            nv[s] = nv.get(s, 0) + 1
            nv[o] = nv.get(o, 0) + 1
            n += 1
        self._size += n
        self.version += n
        return n

    def compact(self) -> None:
        """Rebuild the whole store as array-backed indexes (same content, same orders)."""
        if self._tx_depth:
            raise RuntimeError("compact() inside a transaction")
        from array import array
        self._compact(array("q"))

    # -- array-backed base ---------------------------------------------------------------------
    def _iter_perm(self, x: int):
        """Every triple as (a, b, c) in index x's enumeration order (x: 0 spo, 1 pos, 2 osp)."""
        top = (self._spo, self._pos, self._osp)[x]
        for a, d in top.items():
            for b, e in d.items():
                for c in e:
                    yield a, b, c

    def _current_arrays(self, x: int):
        np = _np()
        from array import array
        buf = array("q")
        for t in self._iter_perm(x):
            buf.extend(t)
        arr = np.frombuffer(buf, dtype=np.int64).reshape(-1, 3) if buf else np.zeros((0, 3), np.int64)
        return arr[:, 0], arr[:, 1], arr[:, 2]

    def _compact(self, buf) -> int:
        np = _np()
        i32 = np.int32
        cur = [self._current_arrays(x) for x in range(3)]
        n_cur = len(cur[0][0])
        n_new = len(buf) // 3
        # one (S, P, O) buffer: the new triples at the end; the first n_cur slots take the
        # current content in each index's own order in turn
        full = [np.empty(n_cur + n_new, i32) for _ in range(3)]
        if n_new:
            new = np.frombuffer(buf, dtype=np.int64 if buf.itemsize == 8 else np.int32).reshape(-1, 3)
            for k in range(3):
                full[k][n_cur:] = new[:, k]
            del new
            with contextlib.suppress(BufferError, TypeError, ValueError):
                del buf[:]  # consumed: free it before the indexes are built
        m = 1 + max([int(f[n_cur:].max()) for f in full if n_new] +
                    [int(x.max()) for x in cur[0] if n_cur] + [0])

        def fill(x: int) -> tuple[Any, Any, Any]:
            i, j, k = ((0, 1, 2), (1, 2, 0), (2, 0, 1))[x]
            for col, arr in zip((i, j, k), cur[x], strict=True):
                full[col][:n_cur] = arr
            return full[i], full[j], full[k]

        # the spo index first, with the duplicates of the new triples (among themselves or with
        # the current content) found on the way
        perm0, dup = _Perm.build(*fill(0), m, level1=True, dedup=True)
        if dup is not None:
            keep = np.concatenate((np.ones(n_cur, bool), ~dup[n_cur:]))
            full = [f[keep] for f in full]
            del keep, dup
            n_new = len(full[0]) - n_cur
            perm0, _ = _Perm.build(*fill(0), m, level1=True)
        perms = [perm0]
        for x in (1, 2):
            perms.append(_Perm.build(*fill(x), m)[0])
        total = n_cur + n_new
        self._base = _Base(perms, total)
        self._spo, self._pos, self._osp = {}, {}, {}
        self._promoted = (set(), set(), set())
        self._moved = (set(), set(), set())
        self._moved1 = set()
        self._rc = ({}, {}, {})
        self._size = total
        self.version += n_new
        self.epoch += 1
        self.__class__ = _LayeredStore
        return n_new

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
                    self._undo_retract(ch.triple, self._positions.pop(ch.version, []))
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


# ---------------------------------------------------------------------------------- array-backed base
_NP = None


def _np():
    """numpy, or None if it cannot be imported (then bulk data goes into the dicts)."""
    global _NP
    if _NP is None:
        try:
            import numpy
        except ImportError:  # pragma: no cover - numpy is a dependency
            _NP = False
        else:
            _NP = numpy
    return _NP or None


class _Perm:
    """One index (a -> b -> [c]) as int32 arrays (CSR). The (a, b) groups are sorted by (a, b):
    ``off1[a]:off1[a + 1]`` are a's groups, ``key2s`` their b's (for bisection), ``off2[g]:off2[g +
    1]`` group g's slice of ``val3``, its c's in insertion order. ``key2r`` (and ``rorder``, the
    group numbers) lists a's groups in first-insertion order, the enumeration order."""

    __slots__ = ("_arrays", "key2r", "key2s", "level1", "n1", "off1", "off2", "rorder", "val3")
    _arrays: dict[str, Any]
    key2r: Any
    key2s: Any
    level1: Any
    n1: int
    off1: Any
    off2: Any
    rorder: Any
    val3: Any

    @classmethod
    def build(cls, a, b, c, m: int, level1: bool = False, dedup: bool = False):
        """From the triples (a[i], b[i], c[i]) (int32 arrays) in insertion order: ``(index,
        None)``, or with ``dedup`` and repeated triples ``(None, mask of the repeats)``."""
        np = _np()
        i32 = np.int32
        self = cls()
        n = len(a)
        key = a.astype(np.int64)
        key *= m
        key += b
        order = np.argsort(key, kind="stable")
        ks = key[order]
        del key
        brk = np.empty(n, bool)
        if n:
            brk[0] = True
            np.not_equal(ks[1:], ks[:-1], out=brk[1:])
        del ks
        if dedup and n > 1:
            gid = np.cumsum(brk, dtype=np.int64)
            gid *= m
            gid += c[order]
            srt = np.sort(gid)
            if (srt[1:] == srt[:-1]).any():
                del srt
                o2 = np.argsort(gid, kind="stable")  # ties keep insertion order
                g2 = gid[o2]
                rep = np.concatenate(([False], g2[1:] == g2[:-1]))
                dup = np.zeros(n, bool)
                dup[order[o2[rep]]] = True
                return None, dup
            del srt, gid
        starts = np.flatnonzero(brk)
        del brk
        # groups sorted by (a, b); each group's c's in insertion order (stable sort)
        val3 = c[order]
        first = order[starts]  # the earliest triple of each group
        del order
        ga = a[first]
        gb = b[first].astype(i32)
        off2 = np.empty(len(starts) + 1, i32)
        off2[:-1] = starts
        off2[-1] = n
        del starts
        # the groups of each a in first-insertion order
        rorder = np.lexsort((first, ga)).astype(i32)
        del first
        off1 = np.zeros(m + 1, np.int64)
        np.cumsum(np.bincount(ga, minlength=m), out=off1[1:])
        arrays = dict(off1=off1.astype(i32), key2s=gb, off2=off2, val3=val3.astype(i32, copy=False),
                      rorder=rorder, key2r=gb[rorder])
        del ga, off1
        if level1:  # subjects in first-insertion order (for the full match)
            u, firsts = np.unique(a, return_index=True)
            arrays["level1"] = u[np.argsort(firsts, kind="stable")].astype(i32)
        self._arrays = arrays
        self.n1 = m
        for name, arr in arrays.items():
            setattr(self, name, memoryview(arr))
        if not level1:
            self.level1 = None
        return self, None

    def group(self, a: int, b: int):
        """(lo, hi) of group (a, b) in ``val3``, or None."""
        if not 0 <= a < self.n1:
            return None
        off1 = self.off1
        lo = off1[a]
        hi = off1[a + 1]
        if lo == hi:
            return None
        k = self.key2s
        i = _bisect_left(k, b, lo, hi)
        if i < hi and k[i] == b:
            return self.off2[i], self.off2[i + 1]
        return None

    def keys2(self, a: int):
        """b's of a in first-insertion order."""
        if not 0 <= a < self.n1:
            return ()
        return self.key2r[self.off1[a]:self.off1[a + 1]]

    def has(self, a: int) -> bool:
        return 0 <= a < self.n1 and self.off1[a] < self.off1[a + 1]

    def triples(self):
        """(a, b, c) arrays in this index's enumeration order (a ascending)."""
        np = _np()
        arr = self._arrays
        off2 = arr["off2"].astype(np.int64)
        rorder = arr["rorder"].astype(np.int64)
        sizes = (off2[1:] - off2[:-1])[rorder]
        ga = np.repeat(np.arange(self.n1, dtype=np.int64), np.diff(arr["off1"]).astype(np.int64))
        a = np.repeat(ga, sizes)
        b = np.repeat(arr["key2r"].astype(np.int64), sizes)
        idx = np.repeat(off2[:-1][rorder], sizes)
        starts = np.zeros(len(sizes), np.int64)
        np.cumsum(sizes[:-1], out=starts[1:])
        idx += np.arange(len(a)) - np.repeat(starts, sizes)
        return a, b, arr["val3"][idx].astype(np.int64)

    def nbytes(self) -> int:
        return sum(a.nbytes for a in self._arrays.values())


from bisect import bisect_left as _bisect_left


class _Base:
    __slots__ = ("perms", "size")

    def __init__(self, perms, size: int) -> None:
        self.perms = perms
        self.size = size


#: base groups larger than this are returned as a view instead of a tuple, and not cached
_VIEW_MIN = 256
#: at most this many base lookups are kept in the read cache (then it starts again)
_RC_MAX = 200_000


class _BaseView:
    """A read-only, unpromoted base group: iterable, sized, with membership (not a live view)."""

    __slots__ = ("_a", "_b", "_mv", "_store", "_x")

    def __init__(self, mv, store, x, a, b) -> None:
        self._mv, self._store, self._x, self._a, self._b = mv, store, x, a, b

    def __iter__(self):
        return iter(self._mv)

    def __len__(self) -> int:
        return len(self._mv)

    def __bool__(self) -> bool:
        return len(self._mv) > 0

    def __contains__(self, c) -> bool:
        if self._x == 1:  # (p, o) -> s: ask the (s, p) group, usually small
            g = self._store._base.perms[0].group(c, self._a)
            if g is None:
                return False
            return self._b in self._store._base.perms[0].val3[g[0]:g[1]].tolist()
        return c in self._mv.tolist()

    def __repr__(self) -> str:
        return f"_BaseView({list(self._mv)!r})"


class _LayeredStore(TripleStore):
    """A store whose bulk sits in array-backed indexes (``_base``) with the dicts as the delta.

    Every (index, a, b) group is owned either by the base (unchanged since the compaction) or by
    the dicts: the first write to a base group copies it into the dicts ("promotes" it; that is
    invisible). A promoted group that becomes empty is "moved": like a deleted dict key, it
    comes back at the end if re-added, so enumeration orders are those of the plain dict store.
    """

    __slots__ = ()
    _base: _Base  # always set in a layered store

    # -- reads -------------------------------------------------------------------------------
    def _content(self, x: int, a: int, b: int):
        rc = self._rc[x]
        d = rc.get(a)
        if d is not None:
            r = d.get(b)
            if r is not None:
                return r
        if (a, b) in self._promoted[x]:
            r = ()
        else:
            perm = self._base.perms[x]
            g = perm.group(a, b)
            if g is None:
                r = ()
            else:
                lo, hi = g
                if hi - lo > _VIEW_MIN:
                    return _BaseView(perm.val3[lo:hi], self, x, a, b)
                r = tuple(perm.val3[lo:hi])
        if d is None:
            if len(rc) >= _RC_MAX:
                rc.clear()
            d = rc[a] = {}
        d[b] = r
        return r

    def _get(self, x: int, a: int, b: int):
        d = (self._spo, self._pos, self._osp)[x].get(a)
        if d is not None:
            g = d.get(b)
            if g is not None:
                return g.keys()
        return self._content(x, a, b)

    def __contains__(self, triple: Triple) -> bool:
        s, p, o = triple
        d = self._spo.get(s)
        if d is not None:
            g = d.get(p)
            if g is not None:
                return o in g
        return o in self._content(0, s, p)

    def objects(self, s: int, p: int):
        d = self._spo.get(s)
        if d is not None:
            g = d.get(p)
            if g is not None:
                return g.keys()
        d = self._rc[0].get(s)
        if d is not None:
            r = d.get(p)
            if r is not None:
                return r
        return self._content(0, s, p)

    def subjects(self, p: int, o: int):
        d = self._pos.get(p)
        if d is not None:
            g = d.get(o)
            if g is not None:
                return g.keys()
        d = self._rc[1].get(p)
        if d is not None:
            r = d.get(o)
            if r is not None:
                return r
        return self._content(1, p, o)

    def predicates(self, s: int, o: int):
        d = self._osp.get(o)
        if d is not None:
            g = d.get(s)
            if g is not None:
                return g.keys()
        d = self._rc[2].get(o)
        if d is not None:
            r = d.get(s)
            if r is not None:
                return r
        return self._content(2, o, s)

    def first_object(self, s: int, p: int) -> int | None:
        for o in self.objects(s, p):
            return o
        return None

    def _level2(self, x: int, a: int) -> list:
        """The b's under a in index x, in the order of the plain dict store."""
        moved = self._moved[x]
        out = list(self._base.perms[x].keys2(a))
        if out and moved:
            out = [b for b in out if (a, b) not in moved]
        ov = (self._spo, self._pos, self._osp)[x].get(a)
        if ov:
            if out or moved:
                pr = self._promoted[x]
                out.extend(b for b in ov if (a, b) not in pr or (a, b) in moved)
            else:
                out.extend(ov)
        return out

    def _level1_spo(self) -> list:
        perm = self._base.perms[0]
        moved1 = self._moved1
        out = [s for s in perm.level1 if s not in moved1] if moved1 else list(perm.level1)
        has = perm.has
        out.extend(s for s in self._spo if s in moved1 or not has(s))
        return out

    def properties_of(self, s: int):
        return self._level2(0, s)

    def incoming(self, o: int) -> Iterator[tuple[int, int]]:
        for s in self._level2(2, o):
            for p in self._get(2, o, s):
                yield s, p

    def subjects_of_property(self, p: int) -> Iterator[int]:
        seen: dict[int, None] = {}
        for o in self._level2(1, p):
            for s in self._get(1, p, o):
                if s not in seen:
                    seen[s] = None
                    yield s

    def match(self, s: int | None = None, p: int | None = None, o: int | None = None) -> Iterator[Triple]:
        if s is not None:
            if p is not None:
                if o is not None:
                    if (s, p, o) in self:
                        yield (s, p, o)
                else:
                    for o2 in self.objects(s, p):
                        yield (s, p, o2)
            elif o is not None:
                for p2 in self.predicates(s, o):
                    yield (s, p2, o)
            else:
                for p2 in self._level2(0, s):
                    for o2 in self._get(0, s, p2):
                        yield (s, p2, o2)
        elif p is not None:
            if o is not None:
                for s2 in self.subjects(p, o):
                    yield (s2, p, o)
            else:
                for o2 in self._level2(1, p):
                    for s2 in self._get(1, p, o2):
                        yield (s2, p, o2)
        elif o is not None:
            for s2 in self._level2(2, o):
                for p2 in self._get(2, o, s2):
                    yield (s2, p2, o)
        else:
            for s2 in self._level1_spo():
                for p2 in self._level2(0, s2):
                    for o2 in self._get(0, s2, p2):
                        yield (s2, p2, o2)

    def _iter_perm(self, x: int):
        if x == 0:
            yield from self.match()
            return
        perm = self._base.perms[x]
        top = (self._spo, self._pos, self._osp)[x]
        keys = [a for a in range(perm.n1) if perm.has(a)]
        keys = sorted(set(keys).union(top))
        for a in keys:
            for b in self._level2(x, a):
                for c in self._get(x, a, b):
                    yield a, b, c

    def _current_arrays(self, x: int):
        if not any(self._promoted) and not self._spo:  # untouched base: its arrays as they are
            return self._base.perms[x].triples() if x else _spo_in_match_order(self._base.perms[0])
        return TripleStore._current_arrays(self, x)

    # -- changes -----------------------------------------------------------------------------
    def _promote(self, x: int, a: int, b: int) -> None:
        key = (a, b)
        pr = self._promoted[x]
        if key in pr:
            return
        perm = self._base.perms[x]
        g = perm.group(a, b)
        if g is None:
            return
        pr.add(key)
        d = self._rc[x].get(a)
        if d is not None:
            d.pop(b, None)
        top = (self._spo, self._pos, self._osp)[x]
        d = top.get(a)
        if d is None:
            d = top[a] = {}
        d[b] = dict.fromkeys(perm.val3[g[0]:g[1]].tolist())

    def add(self, s: int, p: int, o: int) -> bool:
        if (s, p, o) in self:
            return False
        self._promote(0, s, p)
        self._promote(1, p, o)
        self._promote(2, o, s)
        return TripleStore.add(self, s, p, o)

    def remove(self, s: int, p: int, o: int) -> bool:
        if (s, p, o) not in self:
            return False
        self._promote(0, s, p)
        self._promote(1, p, o)
        self._promote(2, o, s)
        TripleStore.remove(self, s, p, o)
        moves: list[Any] = []
        for x, a, b, top in ((0, s, p, self._spo), (1, p, o, self._pos), (2, o, s, self._osp)):
            key = (a, b)
            if key in self._promoted[x] and key not in self._moved[x]:
                d = top.get(a)
                if d is None or b not in d:
                    self._moved[x].add(key)
                    moves.append((x, key))
        if s not in self._spo and s not in self._moved1 and self._base.perms[0].has(s):
            pr = self._promoted[0]
            if all((s, b) in pr for b in self._base.perms[0].keys2(s)):
                self._moved1.add(s)
                moves.append((-1, s))
        if self._tx_depth:
            self._positions[self.version] = (self._positions.get(self.version, []), moves)
        return True

    def _undo_retract(self, triple: Triple, info) -> None:
        positions, moves = info if info else ([], [])
        self.add(*triple)
        self._restore_positions(positions)
        for x, key in moves:
            if x < 0:
                self._moved1.discard(key)
            else:
                self._moved[x].discard(key)


def _spo_in_match_order(perm: _Perm):
    """The base's spo triples in full-match order (subjects in first-insertion order)."""
    np = _np()
    a, b, c = perm.triples()
    if perm.level1 is None or not len(a):
        return a, b, c
    rank = np.empty(perm.n1, np.int64)
    rank[np.asarray(perm.level1)] = np.arange(len(perm.level1))
    order = np.argsort(rank[a], kind="stable")
    return a[order], b[order], c[order]
