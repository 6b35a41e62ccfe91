#!/usr/bin/python3
"""Writes the small VTK test files under tests/data/vtu/ and tests/data/vtk/ (the binary and compressed
variants that cannot be written by hand). Deterministic: rerunning gives the same bytes.

Layouts follow "VTK File Formats" (XML section) and vtkXMLDataParser: inline binary is base64 of
[header][data]; a compressed array's header is [nblocks][blockSize][lastBlockSize][compressed sizes]
followed by the zlib blocks; appended offsets count bytes (raw) or characters (base64) after the '_'.
The legacy BINARY files are big-endian, as vtkDataWriter writes them.

Usage: tools/make_test_vtu.py [output root, default tests/data]
"""
import base64
import gzip
import os
import struct
import sys
import zlib

# Two tetrahedra sharing the face (1, 2, 3); both positively oriented.
POINTS = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (1.0, 1.0, 1.0)]
TETS = [(0, 1, 2, 3), (1, 2, 3, 4)]
TEMPERATURE = [x + 2 * y + 3 * z for x, y, z in POINTS]        # Float64 point scalars
VELOCITY = [(x, -y, 2 * z) for x, y, z in POINTS]              # Float32 point vectors
MATERIAL = [7, 9]                                              # Int32 cell scalars

# A small block size so that every compressed array spans several blocks and a partial last one.
BLOCK_SIZE = 16

FORMATS = {"Float32": "f", "Float64": "d", "Int32": "i", "Int64": "q", "UInt8": "B", "UInt32": "I", "UInt64": "Q"}


def pack(type_name, values, order):
    return struct.pack(order + FORMATS[type_name] * len(values), *values)


def compressed_blocks(raw, header_fmt, order):
    blocks = [raw[i:i + BLOCK_SIZE] for i in range(0, len(raw), BLOCK_SIZE)]
    datas = [zlib.compress(b, 9) for b in blocks]
    last = len(blocks[-1]) if blocks and len(blocks[-1]) != BLOCK_SIZE else 0
    header = struct.pack(order + header_fmt * (3 + len(blocks)), len(blocks), BLOCK_SIZE, last, *[len(d) for d in datas])
    return header, b"".join(datas)


class Encoder:
    """Encodes arrays for one file variant: format ascii/binary/appended, raw/base64, zlib or not."""

    def __init__(self, fmt, appended_encoding="raw", zlib_on=False, header="UInt32", order="<", separate=False):
        self.fmt, self.appended_encoding, self.zlib_on = fmt, appended_encoding, zlib_on
        self.header, self.order, self.separate = header, order, separate
        self.header_fmt = "I" if header == "UInt32" else "Q"
        self.appended = b""

    def payload(self, raw):
        """Header and data as bytes, and whether they are base64-encoded apart (VTK does so when compressed)."""
        if self.zlib_on:
            header, data = compressed_blocks(raw, self.header_fmt, self.order)
            return header, data, True
        return struct.pack(self.order + self.header_fmt, len(raw)), raw, self.separate

    def b64(self, header, data, apart):
        if apart:
            return base64.b64encode(header) + base64.b64encode(data)
        return base64.b64encode(header + data)

    def data_array(self, type_name, name, values, components=1, indent="        "):
        attrs = f'type="{type_name}"' + (f' Name="{name}"' if name else "")
        if components != 1:
            attrs += f' NumberOfComponents="{components}"'
        if self.fmt == "ascii":
            text = " ".join(repr(v) if isinstance(v, float) else str(v) for v in values)
            return f'{indent}<DataArray {attrs} format="ascii">\n{indent}  {text}\n{indent}</DataArray>\n'
        header, data, apart = self.payload(pack(type_name, values, self.order))
        if self.fmt == "binary":
            text = self.b64(header, data, apart).decode()
            return f'{indent}<DataArray {attrs} format="binary">\n{indent}  {text}\n{indent}</DataArray>\n'
        offset = len(self.appended)
        if self.appended_encoding == "raw":
            self.appended += header + data
        else:
            self.appended += self.b64(header, data, apart)
        return f'{indent}<DataArray {attrs} format="appended" offset="{offset}"/>\n'


def vtu_piece(enc, points, cells, types, temperature=None, velocity=None, material=None):
    out = f'    <Piece NumberOfPoints="{len(points)}" NumberOfCells="{len(cells)}">\n'
    out += '      <PointData Scalars="temperature" Vectors="velocity">\n'
    if velocity is not None:  # written first so that only the Scalars attribute makes temperature the default
        out += enc.data_array("Float32", "velocity", [c for v in velocity for c in v], 3)
    if temperature is not None:
        out += enc.data_array("Float64", "temperature", temperature)
    out += "      </PointData>\n"
    out += '      <CellData Scalars="material">\n'
    if material is not None:
        out += enc.data_array("Int32", "material", material)
    out += "      </CellData>\n"
    out += "      <Points>\n" + enc.data_array("Float32", "Points", [c for p in points for c in p], 3) + "      </Points>\n"
    conn = [v for c in cells for v in c]
    offsets, end = [], 0
    for c in cells:
        end += len(c)
        offsets.append(end)
    out += "      <Cells>\n"
    out += enc.data_array("Int64", "connectivity", conn)
    out += enc.data_array("Int64", "offsets", offsets)
    out += enc.data_array("UInt8", "types", types)
    out += "      </Cells>\n    </Piece>\n"
    return out


def vtu_file(enc, pieces):
    attrs = f'type="UnstructuredGrid" version="1.0" byte_order="{"LittleEndian" if enc.order == "<" else "BigEndian"}"'
    attrs += f' header_type="{enc.header}"'
    if enc.zlib_on:
        attrs += ' compressor="vtkZLibDataCompressor"'
    body = "".join(vtu_piece(enc, *p) for p in pieces)
    text = f'<?xml version="1.0"?>\n<!-- tetscan test file, written by tools/make_test_vtu.py -->\n'
    text += f"<VTKFile {attrs}>\n  <UnstructuredGrid>\n{body}  </UnstructuredGrid>\n"
    data = text.encode()
    if enc.fmt == "appended":
        data += f'  <AppendedData encoding="{enc.appended_encoding}">\n   _'.encode() + enc.appended
        data += b"\n  </AppendedData>\n"
    return data + b"</VTKFile>\n"


TWO_TETS = (POINTS, TETS, [10, 10], TEMPERATURE, VELOCITY, MATERIAL)

VTU_VARIANTS = {
    "two_tets_ascii.vtu": Encoder("ascii"),
    "two_tets_base64.vtu": Encoder("binary"),
    "two_tets_base64_separate_header.vtu": Encoder("binary", separate=True),
    "two_tets_base64_zlib_uint32.vtu": Encoder("binary", zlib_on=True),
    "two_tets_base64_zlib_uint64.vtu": Encoder("binary", zlib_on=True, header="UInt64"),
    "two_tets_appended_raw.vtu": Encoder("appended"),
    "two_tets_appended_raw_uint64_bigendian.vtu": Encoder("appended", header="UInt64", order=">"),
    "two_tets_appended_base64.vtu": Encoder("appended", appended_encoding="base64"),
    "two_tets_appended_raw_zlib.vtu": Encoder("appended", zlib_on=True),
    "two_tets_appended_base64_zlib.vtu": Encoder("appended", appended_encoding="base64", zlib_on=True, header="UInt64"),
}


def legacy_binary(points, cells, types, point_scalars, cell_scalars, field_first=False):
    """A big-endian BINARY legacy file with the classic CELLS layout."""
    out = b"# vtk DataFile Version 3.0\ntetscan binary test\nBINARY\nDATASET UNSTRUCTURED_GRID\n"
    if field_first:
        out += b"FIELD FieldData 1\nTimeValue 1 1 double\n" + struct.pack(">d", 2.5) + b"\n"
    out += f"POINTS {len(points)} float\n".encode() + struct.pack(">" + "f" * 3 * len(points), *[c for p in points for c in p]) + b"\n"
    ints = [v for c in cells for v in [len(c), *c]]
    out += f"CELLS {len(cells)} {len(ints)}\n".encode() + struct.pack(">" + "i" * len(ints), *ints) + b"\n"
    out += f"CELL_TYPES {len(cells)}\n".encode() + struct.pack(">" + "i" * len(types), *types) + b"\n"
    out += f"POINT_DATA {len(points)}\nSCALARS temperature double 1\nLOOKUP_TABLE default\n".encode()
    out += struct.pack(">" + "d" * len(point_scalars), *point_scalars) + b"\n"
    out += f"VECTORS velocity float\n".encode() + struct.pack(">" + "f" * 3 * len(points), *[c for v in VELOCITY for c in v]) + b"\n"
    out += f"CELL_DATA {len(cells)}\nSCALARS material int\nLOOKUP_TABLE default\n".encode()
    out += struct.pack(">" + "i" * len(cell_scalars), *cell_scalars) + b"\n"
    return out


def legacy_binary_51():
    """VTK 5.1 layout: CELLS nOffsets nConnectivity, then OFFSETS and CONNECTIVITY vtktypeint64 arrays."""
    out = b"# vtk DataFile Version 5.1\ntetscan binary 5.1 test\nBINARY\nDATASET UNSTRUCTURED_GRID\n"
    out += f"POINTS {len(POINTS)} double\n".encode() + struct.pack(">" + "d" * 15, *[c for p in POINTS for c in p]) + b"\n"
    out += b"CELLS 3 8\nOFFSETS vtktypeint64\n" + struct.pack(">qqq", 0, 4, 8) + b"\n"
    out += b"CONNECTIVITY vtktypeint64\n" + struct.pack(">" + "q" * 8, *[v for t in TETS for v in t]) + b"\n"
    out += b"CELL_TYPES 2\n" + struct.pack(">ii", 10, 10) + b"\n"
    out += b"POINT_DATA 5\nSCALARS temperature float 1\nLOOKUP_TABLE default\n"
    out += struct.pack(">" + "f" * 5, *TEMPERATURE) + b"\n"
    out += b"METADATA\nINFORMATION 0\n\n"
    return out


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "tests", "data")
    vtu_dir, vtk_dir = os.path.join(root, "vtu"), os.path.join(root, "vtk")
    os.makedirs(vtu_dir, exist_ok=True)
    os.makedirs(vtk_dir, exist_ok=True)
    for name, enc in VTU_VARIANTS.items():
        with open(os.path.join(vtu_dir, name), "wb") as f:
            f.write(vtu_file(enc, [TWO_TETS]))
    # Two pieces: the second one's point indices are local to it.
    with open(os.path.join(vtu_dir, "two_pieces_base64_zlib.vtu"), "wb") as f:
        first = (POINTS[:4], [TETS[0]], [10], TEMPERATURE[:4], VELOCITY[:4], MATERIAL[:1])
        second = ([POINTS[1], POINTS[2], POINTS[3], POINTS[4]], [(0, 1, 2, 3)], [10], TEMPERATURE[1:], VELOCITY[1:],
                  MATERIAL[1:])
        f.write(vtu_file(Encoder("binary", zlib_on=True), [first, second]))
    with open(os.path.join(vtk_dir, "two_tets_binary.vtk"), "wb") as f:
        f.write(legacy_binary(POINTS, TETS, [10, 10], TEMPERATURE, MATERIAL))
    with open(os.path.join(vtk_dir, "two_tets_binary_field_first.vtk"), "wb") as f:
        f.write(legacy_binary(POINTS, TETS, [10, 10], TEMPERATURE, MATERIAL, field_first=True))
    with open(os.path.join(vtk_dir, "two_tets_binary_51.vtk"), "wb") as f:
        f.write(legacy_binary_51())
    # gzip with a fixed mtime so that the bytes do not change from run to run.
    with open(os.path.join(vtk_dir, "two_tets_ascii.vtk"), "rb") as f:
        ascii_bytes = f.read()
    with open(os.path.join(vtk_dir, "two_tets_ascii.vtk.gz"), "wb") as f:
        f.write(gzip.compress(ascii_bytes, compresslevel=9, mtime=0))
    with open(os.path.join(vtu_dir, "two_tets_appended_raw.vtu"), "rb") as f:
        raw_bytes = f.read()
    with open(os.path.join(vtu_dir, "two_tets_appended_raw.vtu.gz"), "wb") as f:
        f.write(gzip.compress(raw_bytes, compresslevel=9, mtime=0))


if __name__ == "__main__":
    main()
