#!/usr/bin/env bash
# Hostile inputs at the command line (the exit codes and limits of docs/cli.md "Input limits"):
# tiny files that declare huge sizes, sizes that would wrap, numbers that are not numbers. Each is refused with its documented exit code and
# message, and no command grows past 300 MB before refusing (peak RSS of the child, measured).
#
# usage: cli_hostile.sh FURROW WORK_DIR
set -uo pipefail
furrow=$1
work=$2
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1

python3 - "$furrow" <<'PY'
import json, os, resource, struct, subprocess, sys, zlib

furrow = sys.argv[1]
failures = 0

def png(width, height):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 64)) + chunk(b"IEND", b"")

def exr(attributes):
    out = b"\x76\x2f\x31\x01\x02\x00\x00\x00"
    for name, kind, value, declared in attributes:
        out += name + b"\0" + kind + b"\0" + struct.pack("<I", len(value) if declared is None else declared) + value
    return out

def box(x1, y1):
    return struct.pack("<4i", 0, 0, x1, y1)

window = [(b"channels", b"chlist", b"R\0" + struct.pack("<iiii", 1, 0, 1, 1) + b"\0", None),
          (b"compression", b"compression", b"\0", None)]

def glb(accessor_count):
    bin_ = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    doc = {"asset": {"version": "2.0"}, "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}],
           "buffers": [{"byteLength": len(bin_)}], "bufferViews": [{"buffer": 0, "byteLength": 36}],
           "accessors": [{"bufferView": 0, "componentType": 5126, "count": accessor_count, "type": "VEC3"}]}
    j = json.dumps(doc).encode()
    j += b" " * (-len(j) % 4)
    body = struct.pack("<I", len(j)) + b"JSON" + j + struct.pack("<I", len(bin_)) + b"BIN\0" + bin_
    return b"glTF" + struct.pack("<II", 2, 12 + len(body)) + body

files = {
    "huge.ply": b"ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
    "early.ply": b"ply\nformat ascii 1.0\nproperty float x\nend_header\n",
    "many.off": b"OFF\n100000000 100000000 0\n0 0 0\n",
    "wrap.glb": glb(1537228672809129302),
    "index.obj": b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 100000000000000000000\n",
    "nan.obj": b"v nan 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
    "attr.exr": exr(window + [(b"dataWindow", b"box2i", box(7, 7), None),
                              (b"displayWindow", b"box2i", box(7, 7), None),
                              (b"comments", b"string", b"tiny", 0x7fffffff)]),
    "window.exr": exr(window + [(b"dataWindow", b"box2i", box(99999, 99999), None),
                                (b"displayWindow", b"box2i", box(99999, 99999), None)]) + b"\0",
    "lines.exr": exr(window + [(b"dataWindow", b"box2i", box(15000, 15000), None),
                               (b"displayWindow", b"box2i", box(15000, 15000), None)]) + b"\0" * 64,
    "huge.png": png(20000, 20000),
    "tall.png": png(10000, 10000),
}
for name, data in files.items():
    with open(name, "wb") as f:
        f.write(data)

cases = [  # exit code, message part, command
    (3, "element vertex declares 1000000000000 rows, expected at most 4294967295", ["smooth", "huge.ply", "-o", "o.obj"]),
    (3, "line 3: a property before any element", ["smooth", "early.ply", "-o", "o.obj"]),
    (3, "declares 100000000 vertices and 100000000 faces, more than its", ["smooth", "many.off", "-o", "o.obj"]),
    (3, "POSITION accessor 0 has 1537228672809129302 elements", ["smooth", "wrap.glb", "-o", "o.obj"]),
    (3, "face index \"100000000000000000000\"", ["smooth", "index.obj", "-o", "o.obj"]),
    (3, "coordinate 1 is \"nan\", expected a finite number", ["smooth", "nan.obj", "-o", "o.obj"]),
    (3, "declares its attribute 'comments' of 2147483647 bytes", ["info", "attr.exr"]),
    (3, "data window width is 100000, above the limit of 65536", ["info", "window.exr"]),
    (3, "chunks (15001 x 15001 texels), more than its", ["info", "lines.exr"]),
    (3, "width x height is 400000000, above the limit of 268435456", ["info", "huge.png"]),
    (3, "declares 10000 x 10000 texels", ["info", "tall.png"]),
    (3, "at deflate's largest ratio", ["info", "tall.png", "--limits", "texels=1e9"]),
    (3, "width x height is 100000000, above the limit of 1000", ["info", "tall.png", "--limits", "texels=1000"]),
    (2, "--limits 'pixels=5': expected NAME=VALUE", ["info", "tall.png", "--limits", "pixels=5"]),
]
for code, part, args in cases:
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    p = subprocess.run([furrow] + args, capture_output=True, text=True)
    rss_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    err = p.stderr.strip()
    problems = []
    if p.returncode != code:
        problems.append(f"exit {p.returncode}, expected {code}")
    if part not in err:
        problems.append(f"stderr lacks '{part}'")
    if len(err.splitlines()) != 1 or not err.startswith(f"furrow {args[0]}: error: "):
        problems.append("not one 'furrow CMD: error:' line")
    if p.stdout:
        problems.append(f"stdout '{p.stdout.strip()}'")
    # ru_maxrss of children is the largest of any child so far: only a growth is this one's.
    if rss_mb > 300 and rss_mb * 1024 > before:
        problems.append(f"peak RSS {rss_mb:.0f} MB")
    if os.path.exists("o.obj"):
        problems.append("wrote o.obj")
    if problems:
        failures += 1
        print(f"FAIL: furrow {' '.join(args)}: {'; '.join(problems)}: {err}")
print(f"largest peak RSS of a refusal: {resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024:.0f} MB")
sys.exit(1 if failures else 0)
PY
rc=$?
[ "$rc" = 0 ] || { echo "cli hostile: failures"; exit 1; }
echo "cli hostile: ok"
