"""Many LCM messages of one type decoded at once into numpy columns (dexmon report).

The layout comes from the type's .lcm definition, which the build puts beside lcm-gen's
Python types (build/lcm/python/dexmon/NAME.lcm): primitive fields, fixed or variable arrays
and strings, big-endian after the 8-byte fingerprint. Messages of one length whose strings and
array sizes are the same share a numpy structured dtype and decode in one step. Every message
must carry the type's fingerprint (`_get_packed_fingerprint()` of the generated class; others
are counted as undecodable), and the first message of each layout must decode to the same
values with lcm-gen's own decoder (else LayoutError: the definition and the generated types
are out of step). Without the .lcm file each message goes through lcm-gen's decoder.
"""
import os
import re
import struct

import numpy as np

PRIM = {"int8_t": "i1", "int16_t": ">i2", "int32_t": ">i4", "int64_t": ">i8", "float": ">f4", "double": ">f8",
        "boolean": "i1", "byte": "u1"}


class LayoutError(Exception):
    pass


def parse(text):
    """[(type, name, [dim, ...])] of the struct of an .lcm file; a dim is a number or the
    name of an earlier integer field."""
    text = re.sub(r"//[^\n]*|/\*.*?\*/", "", text, flags=re.S)
    body = re.search(r"struct\s+\w+\s*\{(.*)\}", text, re.S).group(1)
    fields = []
    for stmt in (s.strip() for s in body.split(";")):
        if not stmt or stmt.startswith("const"):
            continue
        m = re.fullmatch(r"([\w.]+)\s+(\w+)\s*((?:\[\s*\w+\s*\]\s*)*)", stmt)
        if not m or (m.group(1) not in PRIM and m.group(1) != "string"):
            raise LayoutError(f"unsupported declaration '{stmt}'")
        dims = [int(d) if d.isdigit() else d for d in re.findall(r"\[\s*(\w+)\s*\]", m.group(3))]
        fields.append((m.group(1), m.group(2), dims))
    return fields


def layout(fields, msg):
    """The structured dtype of one encoded message, and the (offset, bytes) that every message
    of that layout repeats (string lengths, array sizes)."""
    sizers = {d for _, _, dims in fields for d in dims if isinstance(d, str)}
    off, spec, fixed, value = 8, {"names": [], "formats": [], "offsets": []}, [], {}
    for typ, name, dims in fields:
        if typ == "string":
            n = struct.unpack_from(">I", msg, off)[0]
            fixed.append((off, msg[off:off + 4]))
            fmt, at, size = f"S{n}", off + 4, 4 + n
        else:
            dt = np.dtype(PRIM[typ])
            shape = tuple(value[d] if isinstance(d, str) else d for d in dims)
            fmt, at, size = ((dt, shape) if shape else dt), off, dt.itemsize * int(np.prod(shape, dtype=int))
            if name in sizers:
                value[name] = int(np.frombuffer(msg, dt, 1, off)[0])
                fixed.append((off, msg[off:off + dt.itemsize]))
        if off + size > len(msg):
            raise LayoutError(f"field {name} ends past the message ({len(msg)} bytes)")
        for k, v in (("names", name), ("formats", fmt), ("offsets", at)):
            spec[k].append(v)
        off += size
    if off != len(msg):
        raise LayoutError(f"{len(msg) - off} bytes after the last field")
    return np.dtype(dict(spec, itemsize=len(msg))), fixed


def _native(col, boolean):
    """A column in native byte order; strings as str objects, booleans as bool."""
    if col.dtype.kind == "S":
        u, inv = np.unique(col, return_inverse=True)
        return np.array([s.decode("utf-8", "replace") for s in u], object)[inv]
    return col != 0 if boolean else col.astype(col.dtype.newbyteorder("="))


def _same(a, b):
    if isinstance(b, str):
        return a == b
    a, b = np.asarray(a), np.asarray(list(b) if isinstance(b, map) else b)
    if a.shape != b.shape:
        return False
    return bool(np.all((a == b) | (np.isnan(a.astype(float)) & np.isnan(b.astype(float)))))


class Columns:
    """decode(cls, datas, names): [{name: array}] per run of one layout shape (rows in input
    order within each), and the count of messages that do not decode."""

    def __init__(self, types_dir):
        self.dir, self.defs, self.checked = types_dir, {}, set()

    def _fields(self, cls):
        name = cls.__name__
        if name not in self.defs:
            path = os.path.join(self.dir, "dexmon", name + ".lcm")
            try:
                with open(path) as f:
                    self.defs[name] = parse(f.read())
            except OSError:
                self.defs[name] = None
        return self.defs[name]

    def decode(self, cls, datas, names):
        fields = self._fields(cls)
        if fields is None:
            return self._slow(cls, datas, names)
        fp, out, bad = cls._get_packed_fingerprint(), [], 0
        lens = np.fromiter(map(len, datas), np.int64, len(datas))
        for n in np.unique(lens):
            idx = np.flatnonzero(lens == n)
            rows = np.frombuffer(b"".join(datas[i] for i in idx), np.uint8).reshape(len(idx), n)
            ok = (rows[:, :8] == np.frombuffer(fp, np.uint8)).all(axis=1) if n >= 8 else np.zeros(len(idx), bool)
            groups, dropped = self._groups(cls, fields, rows[ok], idx[ok], names)
            out += groups
            bad += int((~ok).sum()) + dropped
        return self._merge(out), bad

    def _groups(self, cls, fields, rows, idx, names):
        """[(input indices, columns)] per layout, and the count of rows that fit none."""
        out, boolean = [], {n for t, n, _ in fields if t == "boolean"}
        while len(rows):
            try:
                dt, fixed = layout(fields, rows[0].tobytes())
            except LayoutError:
                return out, len(rows)
            same = np.ones(len(rows), bool)
            for off, b in fixed:
                same &= (rows[:, off:off + len(b)] == np.frombuffer(b, np.uint8)).all(axis=1)
            arr = np.ascontiguousarray(rows[same]).view(dt).ravel()
            self._check(cls, dt, fixed, rows[0].tobytes(), arr[0])
            out.append((idx[same], {k: _native(arr[k], k in boolean) for k in names}))
            rows, idx = rows[~same], idx[~same]
        return out, 0

    def _check(self, cls, dt, fixed, msg, rec):
        key = (cls.__name__, len(msg), tuple(b for _, b in fixed))
        if key in self.checked:
            return
        m = cls.decode(msg)
        for name in dt.names:
            v = rec[name]
            v = v.rstrip(b"\0").decode("utf-8", "replace") if isinstance(v, bytes) else v
            if not _same(v, getattr(m, name)):
                raise LayoutError(f"{cls.__name__}.{name}: {v!r} by its .lcm, {getattr(m, name)!r} by lcm-gen's "
                                  f"decoder (build/lcm out of date? run make)")
        self.checked.add(key)

    @staticmethod
    def _merge(groups):
        """Groups of one shape joined, in input order."""
        by, out = {}, []
        for idx, cols in groups:
            by.setdefault(tuple((k, v.shape[1:]) for k, v in cols.items()), []).append((idx, cols))
        for parts in by.values():
            order = np.argsort(np.concatenate([i for i, _ in parts]), kind="stable")
            out.append({k: np.concatenate([c[k] for _, c in parts])[order] for k in parts[0][1]})
        return out

    @staticmethod
    def _slow(cls, datas, names):
        msgs, bad = [], 0
        for d in datas:
            try:
                msgs.append(cls.decode(d))
            except (ValueError, struct.error):
                bad += 1
        by = {}
        for m in msgs:
            vals = {k: getattr(m, k) for k in names}
            vals = {k: (list(v) if isinstance(v, map) else v) for k, v in vals.items()}
            by.setdefault(tuple((k, np.shape(v)) for k, v in vals.items()), []).append(vals)
        out = [{k: np.array([r[k] for r in rows], object if isinstance(rows[0][k], str) else None)
                for k in names} for rows in by.values()]
        return out, bad
