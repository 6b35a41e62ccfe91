#!/usr/bin/python3
"""Writes the small Gmsh test meshes under tests/data/gmsh/ (ASCII and binary, MSH 2.2 and 4.1,
little- and big-endian). Run from the repository root: python3 tools/make_test_meshes.py

The mesh: a unit hexahedron, a pyramid on its top face, a prism on its +x face, a separate
tetrahedron, and a boundary triangle (which readers skip). Node tags are sparse (1000 i + 7), the
nodes are written in reverse order, and the file carries a scalar $NodeData "temperature"
(x + 2y + 3z) and a vector $ElementData "velocity" (tag, 0, 1) per element.
"""
import os
import struct

NODES = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0, 0, 1), (1, 0, 1), (1, 1, 1), (0, 1, 1),
         (0.5, 0.5, 2), (2, 0, 0), (2, 0, 1), (5, 5, 5), (6, 5, 5), (5, 6, 5), (5, 5, 6)]
TAG = [1000 * i + 7 for i in range(len(NODES))]
ORDER = list(reversed(range(len(NODES))))
# (element tag, gmsh type, entity dim, entity tag, node indices)
ELEMENTS = [(1, 2, 2, 1, [0, 1, 2]),
            (2, 5, 3, 1, [0, 1, 2, 3, 4, 5, 6, 7]),
            (3, 6, 3, 1, [1, 9, 2, 5, 10, 6]),
            (4, 7, 3, 2, [4, 5, 6, 7, 8]),
            (5, 4, 3, 2, [11, 12, 13, 14])]
OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "data", "gmsh")


def temperature(p):
    return p[0] + 2 * p[1] + 3 * p[2]


def data_sections(binary, e):
    s = b""
    s += b'$NodeData\n1\n"temperature"\n1\n0.0\n3\n0\n1\n%d\n' % len(NODES)
    for i in ORDER:
        if binary:
            s += struct.pack(e + "id", TAG[i], temperature(NODES[i]))
        else:
            s += b"%d %r\n" % (TAG[i], temperature(NODES[i]))
    s += b"\n$EndNodeData\n" if binary else b"$EndNodeData\n"
    s += b'$ElementData\n1\n"velocity"\n1\n0.0\n3\n0\n3\n%d\n' % len(ELEMENTS)
    for el in ELEMENTS:
        if binary:
            s += struct.pack(e + "iddd", el[0], float(el[0]), 0.0, 1.0)
        else:
            s += b"%d %r 0 1\n" % (el[0], float(el[0]))
    s += b"\n$EndElementData\n" if binary else b"$EndElementData\n"
    return s


def msh22(binary, e="<"):
    s = b"$MeshFormat\n2.2 %d 8\n" % (1 if binary else 0)
    if binary:
        s += struct.pack(e + "i", 1) + b"\n"
    s += b"$EndMeshFormat\n$PhysicalNames\n1\n3 1 \"volume\"\n$EndPhysicalNames\n"
    s += b"$Nodes\n%d\n" % len(NODES)
    for i in ORDER:
        if binary:
            s += struct.pack(e + "iddd", TAG[i], *map(float, NODES[i]))
        else:
            s += b"%d %r %r %r\n" % (TAG[i], *map(float, NODES[i]))
    s += b"\n$EndNodes\n" if binary else b"$EndNodes\n"
    s += b"$Elements\n%d\n" % len(ELEMENTS)
    for tag, typ, dim, ent, nodes in ELEMENTS:
        if binary:
            s += struct.pack(e + "iii", typ, 1, 2)
            s += struct.pack(e + "i" * (3 + len(nodes)), tag, 99, ent, *[TAG[n] for n in nodes])
        else:
            s += b"%d %d 2 99 %d %s\n" % (tag, typ, ent, b" ".join(b"%d" % TAG[n] for n in nodes))
    s += b"\n$EndElements\n" if binary else b"$EndElements\n"
    return s + data_sections(binary, e)


def entities(binary, e):
    # One point, no curves, one surface, two volumes; the boxes are arbitrary.
    if not binary:
        return (b"$Entities\n1 0 1 2\n1 0 0 0 0\n1 0 0 0 1 1 1 1 5 0\n"
                b"1 0 0 0 1 1 1 1 7 1 1\n2 0 0 0 6 6 6 0 0\n$EndEntities\n")
    s = b"$Entities\n" + struct.pack(e + "QQQQ", 1, 0, 1, 2)
    s += struct.pack(e + "idddQ", 1, 0, 0, 0, 0)
    s += struct.pack(e + "iddddddQiQ", 1, 0, 0, 0, 1, 1, 1, 1, 5, 0)
    s += struct.pack(e + "iddddddQiQi", 1, 0, 0, 0, 1, 1, 1, 1, 7, 1, 1)
    s += struct.pack(e + "iddddddQQ", 2, 0, 0, 0, 6, 6, 6, 0, 0)
    return s + b"\n$EndEntities\n"


def msh41(binary, e="<"):
    s = b"$MeshFormat\n4.1 %d 8\n" % (1 if binary else 0)
    if binary:
        s += struct.pack(e + "i", 1) + b"\n"
    s += b"$EndMeshFormat\n" + entities(binary, e)
    # Two node blocks: the first 5 nodes of ORDER on surface 1 (parametric, so u v follow), the rest on volume 1.
    blocks = [(2, 1, 1, ORDER[:5]), (3, 1, 0, ORDER[5:])]
    s += b"$Nodes\n"
    head = (len(blocks), len(NODES), min(TAG), max(TAG))
    s += struct.pack(e + "QQQQ", *head) if binary else b"%d %d %d %d\n" % head
    for dim, ent, param, idx in blocks:
        extra = dim if param else 0
        if binary:
            s += struct.pack(e + "iiiQ", dim, ent, param, len(idx))
            s += struct.pack(e + "Q" * len(idx), *[TAG[i] for i in idx])
            for i in idx:
                s += struct.pack(e + "d" * (3 + extra), *map(float, NODES[i]), *([0.25] * extra))
        else:
            s += b"%d %d %d %d\n" % (dim, ent, param, len(idx))
            s += b"".join(b"%d\n" % TAG[i] for i in idx)
            for i in idx:
                s += b" ".join(b"%r" % float(v) for v in list(NODES[i]) + [0.25] * extra) + b"\n"
    s += b"\n$EndNodes\n" if binary else b"$EndNodes\n"
    s += b"$Elements\n"
    head = (len(ELEMENTS), len(ELEMENTS), 1, len(ELEMENTS))
    s += struct.pack(e + "QQQQ", *head) if binary else b"%d %d %d %d\n" % head
    for tag, typ, dim, ent, nodes in ELEMENTS:
        if binary:
            s += struct.pack(e + "iiiQ", dim, ent, typ, 1)
            s += struct.pack(e + "Q" * (1 + len(nodes)), tag, *[TAG[n] for n in nodes])
        else:
            s += b"%d %d %d 1\n%d %s\n" % (dim, ent, typ, tag, b" ".join(b"%d" % TAG[n] for n in nodes))
    s += b"\n$EndElements\n" if binary else b"$EndElements\n"
    return s + data_sections(binary, e)


def main():
    os.makedirs(OUT, exist_ok=True)
    files = {"mesh22_ascii.msh": msh22(False), "mesh22_binary.msh": msh22(True),
             "mesh22_binary_be.msh": msh22(True, ">"), "mesh41_ascii.msh": msh41(False),
             "mesh41_binary.msh": msh41(True), "mesh41_binary_be.msh": msh41(True, ">")}
    for name, data in files.items():
        with open(os.path.join(OUT, name), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main()
