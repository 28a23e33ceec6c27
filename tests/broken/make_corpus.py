#!/usr/bin/env python3
"""Writes the broken-file corpus next to this script. Each file is tiny and breaks one
rule; crates/mesh/tests/broken_corpus.rs asserts the specific error for each.
Run: python3 tests/broken/make_corpus.py (deterministic; re-running gives the same bytes)."""
import gzip, os, struct, random

here = os.path.dirname(os.path.abspath(__file__))
files = {}

def text(name, s):
    files[name] = s.encode()

TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"
# --- OBJ ---
text("obj_index_out_of_range.obj", TRI + "f 1 2 4\n")
text("obj_negative_index.obj", TRI + "f -1 -2 -5\n")
text("obj_zero_index.obj", TRI + "f 0 1 2\n")
text("obj_nan.obj", "v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
text("obj_inf.obj", "v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n")
text("obj_huge_coordinate.obj", "v 0 0 0\nv 1 0 1e300\nv 0 1 0\nf 1 2 3\n")
text("obj_bad_number.obj", "v 0 0 0\nv 1.0 abc 0\nv 0 1 0\nf 1 2 3\n")
text("obj_short_vertex.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n")
text("obj_no_faces.obj", TRI)
text("obj_only_degenerate.obj", TRI + "f 1 1 2\nf 1 2 2\n")
files["obj_binary_garbage.obj"] = b"v 0 0 0\n\x00\x01\x02\xff\xfe garbage\n"
# --- OFF ---
text("off_truncated_vertices.off", "OFF\n4 1 0\n0.000000 0.000000 0.000000\n1.000000 0.000000 0.000000\n")
text("off_truncated_faces.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
text("off_extra_data.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n")
text("off_giant_count.off", "OFF\n2147483648 1 0\n0 0 0\n")
text("off_index_out_of_range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n")
text("off_negative_index.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n")
text("off_nan.off", "OFF\n3 1 0\n0 0 0\n1 NaN 0\n0 1 0\n3 0 1 2\n")
text("off_bad_header.off", "OF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
text("off_no_faces.off", "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n")
# --- PLY ---
def ply_header(fmt, nv, nf, vtype="float", extra=""):
    return (f"ply\nformat {fmt} 1.0\nelement vertex {nv}\nproperty {vtype} x\nproperty {vtype} y\n"
            f"property {vtype} z\n{extra}element face {nf}\nproperty list uchar int vertex_indices\nend_header\n").encode()
verts = [(0, 0, 0), (1, 0, 0), (0, 1, 0)]
vb = b"".join(struct.pack("<3f", *v) for v in verts)
files["ply_truncated_binary.ply"] = ply_header("binary_little_endian", 3, 1) + vb + b"\x03" + struct.pack("<i", 0)
files["ply_giant_count.ply"] = ply_header("binary_little_endian", 2**31, 1) + bytes(100)
files["ply_no_end_header.ply"] = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
files["ply_bad_format.ply"] = b"ply\nformat binary_middle_endian 1.0\nelement vertex 0\nend_header\n"
files["ply_unknown_type.ply"] = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float128 x\nend_header\n"
files["ply_missing_z.ply"] = b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n"
files["ply_index_out_of_range_ascii.ply"] = ply_header("ascii", 3, 1) + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"
files["ply_negative_index_binary.ply"] = ply_header("binary_little_endian", 3, 1) + vb + b"\x03" + struct.pack("<3i", 0, -1, 2)
files["ply_nan_binary_be.ply"] = ply_header("binary_big_endian", 3, 1) + struct.pack(">3f", 0, 0, 0) + struct.pack(">3f", float("nan"), 0, 0) + struct.pack(">3f", 0, 1, 0) + b"\x03" + struct.pack(">3i", 0, 1, 2)
files["ply_trailing_data.ply"] = ply_header("ascii", 3, 1) + b"0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 2 1\n"
files["ply_no_faces.ply"] = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n"
# --- STL ---
def stl_tri(a, b, c):
    return struct.pack("<3f", 0, 0, 1) + b"".join(struct.pack("<3f", *p) for p in (a, b, c)) + b"\0\0"
files["stl_truncated_binary.stl"] = bytes(80) + struct.pack("<I", 2) + stl_tri(*verts)
files["stl_short_header.stl"] = bytes(40)
files["stl_trailing_bytes.stl"] = bytes(80) + struct.pack("<I", 1) + stl_tri(*verts) + b"\x01\x02\x03"
files["stl_giant_count.stl"] = bytes(80) + struct.pack("<I", 0xFFFFFFFF) + stl_tri(*verts)
text("stl_ascii_unclosed.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n")
text("stl_ascii_nan.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n")
text("stl_ascii_bad_keyword.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertx 0 0 0\nendloop\nendfacet\nendsolid t\n")
# --- gzip ---
files["gz_corrupt.obj.gz"] = b"\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03" + b"\xde\xad\xbe\xef" * 4
good = gzip.compress((TRI + "f 1 2 3\n").encode() * 20, mtime=0)
files["gz_truncated.obj.gz"] = good[: len(good) // 2]
# --- any format ---
files["empty.obj"] = b""
files["whitespace_only.off"] = b"  \n\t\n"
rng = random.Random(4)
files["garbage.bin"] = bytes([0x7f, 0x45, 0x4c, 0x46]) + bytes(rng.randrange(256) for _ in range(60))

for name, data in files.items():
    with open(os.path.join(here, name), "wb") as f:
        f.write(data)
print(f"wrote {len(files)} files")
