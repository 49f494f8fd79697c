#!/usr/bin/env bash
# ctest cli.export: furrow export end to end on ICT-FaceKit at a small size (four expressions
# onto identity000, the Live Link style CSV take): the engine pack's files, pack.json's grouping
# (no two expressions of one wrinkle map share a mask), the real-time-vs-exact measure, the
# glTF read by the Khronos validator (0 errors) with its morph targets and animation, and the
# error paths (exit codes, messages naming the value, nothing half-written). Skipped (passing)
# where ../shared/data is absent; the validator step needs web/'s packages (tools/install.sh).
set -euo pipefail
furrow=$1 data=$2 out=$3 src=$4
ict=$data/ict-facekit
if [ ! -f "$ict/generic_neutral_mesh.obj" ]; then echo "skipped: $data is not here"; exit 0; fi
rm -rf "$out" && mkdir -p "$out" && cd "$out"
source "$src/tests/ict_job.sh"
write_ict_job 128
"$furrow" export job.json -o pack --evaluate 4 > export.txt 2> export.err || { cat export.err; exit 1; }
grep -F "wrinkle maps (" export.err
grep -F "real-time blend against the exact frames on 4 frame(s)" export.err
# stdout is the files written, each there; no temporary left.
while read -r f; do [ -s "$f" ] || { echo "listed but missing: $f"; exit 1; }; done < export.txt
[ "$(grep -c . export.txt)" -ge 6 ]
if ls pack | grep -q '\.tmp'; then echo "temporary files left:"; ls pack; exit 1; fi

python3 - pack <<'PY'
import json, os, sys
d = sys.argv[1]
j = json.load(open(os.path.join(d, "pack.json")))
assert j["furrow_pack"] == 1 and j["size"] == 128, j
# identity000's UVs span 7 UDIM tiles, the face in 1001 (and some of it, inside the mouth and
# the sockets, in 1002): every map and mask a file per tile.
tiles, face = j["uv_tiles"], j["face_tiles"]
assert tiles == list(range(1001, 1008)) and face[0] == 1001 and set(face) < set(tiles), (tiles, face)
def each_tile(pattern):
    assert "<UDIM>" in pattern, pattern
    for t in tiles:
        assert os.path.getsize(os.path.join(d, pattern.replace("<UDIM>", str(t)))) > 0, (pattern, t)
    return True
assert j["base"] == "base_normal.<UDIM>.png" and each_tile(j["base"])
assert all(each_tile(m["file"]) for m in j["maps"]) and all(each_tile(f) for f in j["masks"].values())
# The wrinkles lie in the face tile; elsewhere a wrinkle map is the base, a mask empty.
read = lambda f: open(os.path.join(d, f), "rb").read()
w0 = j["maps"][0]["file"]
assert read(w0.replace("<UDIM>", "1001")) != read(j["base"].replace("<UDIM>", "1001"))
plain = next(t for t in tiles if t not in face)
assert read(w0.replace("<UDIM>", str(plain))) == read(j["base"].replace("<UDIM>", str(plain)))
files = set(os.listdir(d))
assert len([f for f in files if f.endswith(".png")]) == 7 * (1 + len(j["maps"]) + len(j["masks"])), sorted(files)
names = [e["name"] for e in j["expressions"]]
assert sorted(names) == ["browInnerUp_L", "browInnerUp_R", "jawOpen", "mouthSmile_L"], names
for k, m in enumerate(j["maps"]):
    used = set()
    for name in m["expressions"]:
        e = next(e for e in j["expressions"] if e["name"] == name)
        assert e["map"] == k, e
        masks = set(e["masks"])
        assert masks and not (masks & used), (name, masks, used)  # one map, disjoint masks
        used |= masks
        for r in masks:
            assert r in j["masks"], r
for e in j["expressions"]:
    assert e["map"] == -1 or e["held_share"] >= 0.95 or e["held_share"] == 0, e
ev = j["realtime_vs_exact"]
assert len(ev["frames"]) == 4, ev
for part in ("face", "wrinkles"):
    assert ev[part]["texels"] > 0 and 0 <= ev[part]["mean_degrees"] <= ev[part]["p95_degrees"] <= ev[part]["max_degrees"], ev
    at = ev[part]["max_at"]  # where the largest angle is, to be looked at
    assert at["frame"] in ev["frames"] and at["tile"] in face, at
    assert 0 <= at["x"] < j["size"] and 0 <= at["y"] < j["size"], at
assert ev["wrinkles"]["max_degrees"] <= ev["face"]["max_degrees"], ev  # the wrinkles are of the face
# The weight curves: a row per frame of the take, a column per expression.
rows = open(os.path.join(d, "weights.csv")).read().split("\n")
assert rows[0].split(",")[:2] == ["frame", "time"] and len(rows[0].split(",")) == 6, rows[0]
assert len([r for r in rows[1:] if r]) == j["animation"]["frames"] == 34, len(rows)
print("pack.json: %d maps, real-time vs exact on the face %.3f deg mean, %.3f deg p95; wrinkles %.3f, %.3f"
      % (len(j["maps"]), ev["face"]["mean_degrees"], ev["face"]["p95_degrees"],
         ev["wrinkles"]["mean_degrees"], ev["wrinkles"]["p95_degrees"]))
PY

# The glTF: the Khronos validator, 0 errors; its morph targets named, its animation the take's.
if command -v node > /dev/null && [ -d "$src/web/node_modules/gltf-validator" ]; then
  node "$src/web/test/validate_gltf.mjs" pack/target.glb report.json
  python3 - report.json <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
assert r["issues"]["numErrors"] == 0 and r["issues"]["numWarnings"] == 0, r["issues"]
info = r["info"]
assert info["animationCount"] == 1 and info["drawCallCount"] == 7, info  # a primitive per UDIM tile
assert info["hasMorphTargets"] and info["hasTextures"], info
PY
elif command -v node > /dev/null; then
  echo "web/ has no gltf-validator: bash tools/install.sh installs it (npm ci --prefix web)"; exit 1
else
  echo "the glTF validator step is skipped: no Node.js (bash tools/install.sh installs it)"
fi

# Exported again with fewer measured frames: the viewer's maps of the earlier export go.
if [ -d pack/viewer/frames ]; then
  [ "$(ls pack/viewer/frames | grep -c '^exact\..*\.png$')" = 4 ] || { ls pack/viewer/frames; exit 1; }
  touch pack/viewer/frames/notes.txt
  "$furrow" export job.json -o pack --evaluate 2 > /dev/null 2> export2.err || { cat export2.err; exit 1; }
  [ "$(ls pack/viewer/frames | grep -c '^exact\..*\.png$')" = 2 ] || { echo "stale viewer frames:"; ls pack/viewer/frames; exit 1; }
  [ -f pack/viewer/frames/notes.txt ] || { echo "a file the viewer did not write was removed"; exit 1; }
fi

expect() {  # expect CODE TEXT command...
  local code=$1 text=$2; shift 2
  set +e; "$@" > /dev/null 2> err.txt; local rc=$?; set -e
  if [ "$rc" != "$code" ] || ! grep -qF -- "$text" err.txt; then
    echo "expected exit $code and \"$text\" from: $*"; echo "got exit $rc:"; cat err.txt; exit 1
  fi
}
expect 2 'pack format "bmp": expected one of png, exr' "$furrow" export job.json -o bad --format bmp
expect 2 "--size 50: expected 128..8192" "$furrow" export job.json -o bad --size 50
expect 2 "--green" "$furrow" export job.json -o bad --green z+
expect 3 "missing.json" "$furrow" export missing.json -o bad
[ ! -e bad ]
expect 5 "cannot create the folder '/proc/furrow-export'" "$furrow" export job.json -o /proc/furrow-export
# A take that weighs regions apart cannot be a morph-target animation: refused, nothing written.
cat > regions.json <<'JSON'
{"fps": 30, "keyframes": [{"frame": 1, "weights": {"jawOpen": 0}},
  {"frame": 3, "weights": {"jawOpen": 1}, "regions": {"brow": {"browInnerUp_L": 1}}}]}
JSON
sed 's|"sequence": {[^}]*}|"sequence": {"keyframes": "regions.json"}|; s|"frames": "1-100x3",||' job.json > regions_job.json
expect 3 "weighs regions apart" "$furrow" export regions_job.json -o bad_regions
[ ! -e bad_regions ]  # the folder it made is removed again
echo "cli export: ok"
