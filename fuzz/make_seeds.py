#!/usr/bin/env python3
"""Writes fuzz/seeds/<target>/: small valid meshes of each format plus the broken corpus
of tests/broken/ (mesh targets and gz), then the seeds of scene, wire and session, which
their own targets write with the real encoders (CACTUS_FUZZ_WRITE_SEEDS; this builds
them). Run from anywhere: python3 fuzz/make_seeds.py [--no-rust]"""
import gzip, os, shutil, struct, subprocess, sys

here = os.path.dirname(os.path.abspath(__file__))
broken = os.path.join(here, "..", "tests", "broken")
V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
F = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
obj = "# tet\no t\n" + "".join(f"v {x} {y} {z}\n" for x, y, z in V) + "vt 0 0\nvn 0 0 1\n" + \
      "f 1/1/1 3/1/1 2/1/1\nf 1//1 2//1 4//1\nf -4 -1 -2\ns off\nusemtl m\nf 2 3 4\nf 1 2 3 4\n"
off = "COFF\n# tet\n4 4 6\n" + "".join(f"{x} {y} {z} 255 0 0 255\n" for x, y, z in V) + \
      "".join(f"3 {a} {b} {c}\n" for a, b, c in F)
off_poly = "OFF 5 1 0\n0 0 0\n1 0 0\n1 1 0\n0.5 2 0\n0 1 0\n5 0 1 2 3 4\n"
def ply(fmt, vtype="float"):
    h = (f"ply\nformat {fmt} 1.0\ncomment tet\nelement vertex 4\nproperty {vtype} x\nproperty {vtype} y\n"
         f"property {vtype} z\nproperty uchar red\nelement face 4\nproperty list uchar int vertex_indices\n"
         "element extra 1\nproperty list uchar float junk\nend_header\n").encode()
    if fmt == "ascii":
        return h + "".join(f"{x} {y} {z} 7\n" for x, y, z in V).encode() + \
            "".join(f"3 {a} {b} {c}\n" for a, b, c in F).encode() + b"2 0.5 0.25\n"
    e = "<" if fmt == "binary_little_endian" else ">"
    c = "f" if vtype == "float" else "d"
    body = b"".join(struct.pack(e + "3" + c + "B", x, y, z, 7) for x, y, z in V)
    body += b"".join(struct.pack(e + "B3i", 3, a, b, cc) for a, b, cc in F)
    return h + body + struct.pack(e + "B2f", 2, 0.5, 0.25)
strips = (b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
          b"element tristrips 1\nproperty list int int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n1 1 0\n"
          b"6 0 1 2 3 -1 0\n")
def stl_bin():
    out = bytes(80) + struct.pack("<I", len(F))
    for f in F:
        out += struct.pack("<3f", 0, 0, 1) + b"".join(struct.pack("<3f", *V[i]) for i in f) + b"\0\0"
    return out
stl_ascii = "solid tet\n" + "".join(
    "facet normal 0 0 1\n outer loop\n" + "".join(f"  vertex {V[i][0]} {V[i][1]} {V[i][2]}\n" for i in f) +
    " endloop\nendfacet\n" for f in F) + "endsolid tet\n"
seeds = {
    "obj": {"tet.obj": obj.encode()},
    "off": {"tet.off": off.encode(), "poly.off": off_poly.encode()},
    "ply": {"ascii.ply": ply("ascii"), "le.ply": ply("binary_little_endian"),
            "be.ply": ply("binary_big_endian", "double"), "strips.ply": strips},
    "stl": {"bin.stl": stl_bin(), "ascii.stl": stl_ascii.encode()},
}
# detect: first byte picks the file name (see fuzz_targets/detect.rs).
detect = {}
for i, (fmt, files) in enumerate([("obj", seeds["obj"]), ("off", seeds["off"]), ("ply", seeds["ply"]), ("stl", seeds["stl"])]):
    for name, data in files.items():
        detect[name] = bytes([i]) + data
        detect[name + ".gz"] = bytes([4]) + gzip.compress(data, mtime=0)
seeds["detect"] = detect
# gz: a control byte (see fuzz_targets/gz.rs: bits 0-2 the name, bit 3 tiny limits, bits
# 4-5 the gzip members, bit 6 the level), then the plain mesh, compressed by the target.
gz = {}
for i, fmt in enumerate(["obj", "off", "ply", "stl"]):
    for name, data in seeds[fmt].items():
        gz[name] = bytes([i]) + data
        gz[name + ".tiny_two_members"] = bytes([4 | 8 | 16]) + data
seeds["gz"] = gz
prefix = {"obj": "obj_", "off": "off_", "ply": "ply_", "stl": "stl_", "detect": "gz_", "gz": "-"}
for target, files in seeds.items():
    d = os.path.join(here, "seeds", target)
    os.makedirs(d, exist_ok=True)
    for name, data in files.items():
        with open(os.path.join(d, name), "wb") as f:
            f.write(data)
    for name in sorted(os.listdir(broken)):
        if name.startswith(prefix[target]) or (target == "detect" and name in ("garbage.bin", "empty.obj")):
            shutil.copy(os.path.join(broken, name), os.path.join(d, "broken_" + name))
print("mesh seeds written")
for name in sorted(os.listdir(broken)):
    # The broken corpus through gz too, with the name hint its extension gives.
    if name.endswith((".obj", ".off", ".ply", ".stl")):
        ext = {"obj": 0, "off": 1, "ply": 2, "stl": 3}[name[-3:]]
        with open(os.path.join(broken, name), "rb") as f:
            data = f.read()
        with open(os.path.join(here, "seeds", "gz", "broken_" + name), "wb") as f:
            f.write(bytes([ext]) + data)
if "--no-rust" not in sys.argv:
    env = dict(os.environ, RUSTC_BOOTSTRAP="1")
    for target in ["scene", "wire", "session"]:
        d = os.path.join(here, "seeds", target)
        shutil.rmtree(d, ignore_errors=True)
        env["CACTUS_FUZZ_WRITE_SEEDS"] = d
        subprocess.run(["cargo", "+1.100.0", "fuzz", "run", "-O", "-a", target, "--", "-runs=0"],
                       cwd=here, env=env, check=True)
print("seeds written")
