#!/usr/bin/env bash
# ctest cli.faces_to_atlas_maps: the README's mesh-side commands on the shared faces (ICT
# identity000 and Lee Perry-Smith), landmarks -> correspondence -> maps, at a small size.
# Skipped (passing) where ../shared/data is absent.
set -euo pipefail
furrow=$1 data=$2 out=$3
ict=$data/ict-facekit lps=$data/leeperrysmith
if [ ! -f "$ict/generic_neutral_mesh.obj" ]; then echo "skipped: $data is not here"; exit 0; fi
rm -rf "$out" && mkdir -p "$out" && cd "$out"
"$furrow" landmarks "$ict/identity000.obj" -r "$ict/generic_neutral_mesh.obj" \
  --reference-landmarks "$ict/vertex_indices.json" -o id0.landmarks.json --truth "$ict/vertex_indices.json"
# Found by a new user: the --truth file is an input (an output over it refused, exit 5, the file
# unchanged), and a placement of no size (every pick on one vertex) is refused, not written.
cp "$ict/vertex_indices.json" truth.json
set +e
"$furrow" landmarks "$ict/identity000.obj" -r "$ict/generic_neutral_mesh.obj" \
  --reference-landmarks "$ict/vertex_indices.json" --truth truth.json -o truth.json 2> truth.err
rc_truth=$?
"$furrow" landmarks "$ict/identity000.obj" -r "$ict/generic_neutral_mesh.obj" \
  --reference-landmarks "$ict/vertex_indices.json" --pick jaw_00=0 --pick jaw_01=0 --pick jaw_02=0 \
  -o one_point.json 2> one_point.err
rc_point=$?
set -e
[ "$rc_truth" = 5 ] && grep -q "is an input" truth.err && cmp truth.json "$ict/vertex_indices.json" \
  || { echo "landmarks -o over --truth: exit $rc_truth: $(cat truth.err)"; exit 1; }
[ "$rc_point" = 3 ] && grep -q "is degenerate" one_point.err && [ ! -e one_point.json ] \
  || { echo "landmarks on one point: exit $rc_point: $(cat one_point.err)"; exit 1; }
"$furrow" correspond "$ict/generic_neutral_mesh.obj" -l "$ict/vertex_indices.json" -o neutral.atlas
"$furrow" correspond "$ict/identity000.obj" -l id0.landmarks.json -o id0.atlas --trace id0.trace.json 2>&1 | tee id0.txt
grep -q "flipped triangles 0;" id0.txt
"$furrow" correspond-error --mesh-a "$ict/generic_neutral_mesh.obj" --atlas-a neutral.atlas.obj \
  --mesh-b "$ict/identity000.obj" --correspondence-b id0.atlas.json
# Shared UVs: a face whose own UVs are the atlas (here the atlas OBJ itself) against itself.
"$furrow" correspond-error --mesh-a neutral.atlas.obj --atlas-a neutral.atlas.obj \
  --mesh-b neutral.atlas.obj --atlas-uvs-b | tee self.txt
grep -q "face region (all patches).*mean 0.00 mm" self.txt
# Another face's atlas given as A's: refused (exit 3), not measured as centimetres of error.
set +e
"$furrow" correspond-error --mesh-a "$data/jerry/bs_rest.obj" --atlas-a neutral.atlas.obj \
  --mesh-b "$data/jerry/bs_rest.obj" --atlas-uvs-b 2> other_atlas.txt
rc=$?
set -e
[ "$rc" = 3 ] && grep -q "is not the atlas mesh of" other_atlas.txt || { echo "another face's atlas: exit $rc: $(cat other_atlas.txt)"; exit 1; }
"$furrow" landmarks "$ict/identity000.obj" -r "$ict/generic_neutral_mesh.obj" \
  --reference-landmarks "$ict/vertex_indices.json" -o id0b.landmarks.json 2> id0b.txt
grep -q "^confidence: rms" id0b.txt
"$furrow" correspond "$ict/jawOpen.obj" --correspondence neutral.atlas.json -o jaw.atlas
"$furrow" bake "$ict/identity000.obj" --correspondence id0.atlas.json -o id0.maps --size 256 \
  --trace-picture id0.bake.png --trace id0.bake.json
# Commands without device work trace their host stages (docs/performance.md "Traces").
python3 - id0.trace.json id0.bake.json <<'PY'
import json, sys
def spans(path):
    events = json.load(open(path))["traceEvents"]
    tracks = {e["tid"]: e["args"]["name"] for e in events if e["ph"] == "M"}
    return {e["name"]: (tracks[e["tid"]], e["ts"], e["dur"]) for e in events if e["ph"] == "X"}
c = spans(sys.argv[1])
for name in ["read the face", "place in the atlas", "flattening", "cut along the template",
             "patches", "check", "write the correspondence"]:
    assert c.get(name, ("",))[0] == "host main", (name, c.get(name))
place = c["place in the atlas"]
for name in ["flattening", "patches"]:  # the correspondence's stages inside its span
    assert place[1] <= c[name][1] and c[name][1] + c[name][2] <= place[1] + place[2] + 1, (name, c)
b = spans(sys.argv[2])
for name in ["read the face", "place in the atlas", "bake", "write the maps"]:
    assert b.get(name, ("",))[0] == "host main", (name, b.get(name))
PY
test -s id0.bake.png
"$furrow" landmarks "$lps/LPSHead_head_quads_mcguire.obj" -r "$ict/generic_neutral_mesh.obj" \
  --reference-landmarks "$ict/vertex_indices.json" -o lps.landmarks.json
"$furrow" bake "$lps/LPSHead_head_quads_mcguire.obj" -l lps.landmarks.json -o lps.maps --size 256 \
  --displacement "$lps/Infinite-Level_02_Disp_NoSmoothUV-4096.jpg" --displacement-scale 0.3 2>&1 | tee lps.txt
grep -q "0 triangles flipped" lps.txt
"$furrow" info lps.maps/regions.exr > /dev/null
"$furrow" resample lps.maps/normal.exr "$lps/LPSHead_head_quads_mcguire.obj" -l lps.landmarks.json \
  -o lps.normal.own-uv.exr --size 256
# Its output records its layout: not taken again for an atlas map (exit 3).
set +e
"$furrow" resample lps.normal.own-uv.exr "$lps/LPSHead_head_quads_mcguire.obj" -l lps.landmarks.json \
  -o again.exr --size 256 2> again.err
rc_again=$?
set -e
[ "$rc_again" = 3 ] && grep -q "furrow.space: the face's own UVs" again.err || { echo "resample of an own-UV map: exit $rc_again: $(cat again.err)"; exit 1; }
# Details from the ICT neutral and a smile (256 texels), transferred onto identity000.
"$furrow" bake "$ict/generic_neutral_mesh.obj" --correspondence neutral.atlas.json -o n.maps --size 256
"$furrow" bake "$ict/mouthSmile_L.obj" --correspondence neutral.atlas.json -o s.maps --size 256
mkdir -p details
"$furrow" extract --neutral-map n.maps/normal.exr -m smile=s.maps/normal.exr --mask n.maps/support.exr -o details
"$furrow" transfer -D smile=details/detail_smile.exr --neutral "$ict/generic_neutral_mesh.obj" \
  -e smile="$ict/mouthSmile_L.obj" --neutral-correspondence neutral.atlas.json -t "$ict/identity000.obj" \
  --target-landmarks id0.landmarks.json -w smile=1 -o smile.out --own-size 256
test -s smile.out/normal.1001.exr && test -s smile.out/normal_ts.1004.exr && test -s smile.out/mesh.obj && test -s smile.out/normal_atlas.exr
# The smile's details on the mouth only.
"$furrow" transfer -D smile=details/detail_smile.exr --neutral "$ict/generic_neutral_mesh.obj" \
  -e smile="$ict/mouthSmile_L.obj" --neutral-correspondence neutral.atlas.json -t "$ict/identity000.obj" \
  --target-landmarks id0.landmarks.json -w smile=0 --region-weight mouth:smile=1 -o mouth.out --own-size 128
test -s mouth.out/normal.1001.exr && test -s mouth.out/normal.1007.png
# Bad weights and names: usage errors (exit 2) naming the value.
set +e
"$furrow" transfer -D smile=details/detail_smile.exr --neutral "$ict/generic_neutral_mesh.obj" \
  -e smile="$ict/mouthSmile_L.obj" --neutral-correspondence neutral.atlas.json -t "$ict/identity000.obj" \
  --target-landmarks id0.landmarks.json -w frown=1 -o bad.out 2> bad_name.txt
rc_name=$?
"$furrow" transfer -D smile=details/detail_smile.exr --neutral "$ict/generic_neutral_mesh.obj" \
  -e smile="$ict/mouthSmile_L.obj" --neutral-correspondence neutral.atlas.json -t "$ict/identity000.obj" \
  --target-landmarks id0.landmarks.json -w smile=lots -o bad.out 2> bad_weight.txt
rc_weight=$?
set -e
set +e
"$furrow" transfer -D smile=details/detail_smile.exr --neutral "$ict/generic_neutral_mesh.obj" \
  -e smile="$ict/mouthSmile_L.obj" --neutral-correspondence neutral.atlas.json -t "$ict/identity000.obj" \
  --target-landmarks id0.landmarks.json -w smile=1 --region-weight ears:smile=1 -o bad.out 2> bad_region.txt
rc_region=$?
set -e
[ "$rc_region" = 2 ] && grep -q "ears" bad_region.txt
[ "$rc_name" = 2 ] && grep -q "frown" bad_name.txt
[ "$rc_weight" = 2 ] && grep -q "lots" bad_weight.txt
[ ! -e bad.out ]
# Bad input: one clear error and exit code 3.
set +e
"$furrow" correspond "$ict/identity000.obj" -l "$ict/README.md" -o bad 2> bad.txt
rc=$?
set -e
[ "$rc" = 3 ] && grep -q "README.md" bad.txt
# A correspondence that checks itself: the upper inner lip's points 2 mm behind the lips (on the
# mouth's inside, along the face's forward direction) send the lip patches into the mouth.
# ICT-FaceKit's mesh closes its mouth with a mouth bag: correspond traces again with the bag cut
# away (the lip points then on the cut's edge) and that passes. With --keep-closed-openings the
# first tracing stands: refused with exit 3 naming the landmark file, the patches and --force,
# and --force keeps it with the findings as warnings.
python3 - "$ict" <<'PY'
import json, math, sys
d = sys.argv[1]
v = [tuple(map(float, l.split()[1:4])) for l in open(d + "/generic_neutral_mesh.obj") if l.startswith("v ")]
lm = json.load(open(d + "/vertex_indices.json"))["idx_to_landmark_verts"]
p = [v[i] for i in lm]
c = [sum(q[k] for q in p) / len(p) for k in range(3)]
cov = [[sum((q[a] - c[a]) * (q[b] - c[b]) for q in p) for b in range(3)] for a in range(3)]
def solve(m, b):  # Gauss-Jordan, 3 x 3
    m = [row[:] + [b[i]] for i, row in enumerate(m)]
    for i in range(3):
        k = max(range(i, 3), key=lambda r: abs(m[r][i])); m[i], m[k] = m[k], m[i]
        for r in range(3):
            if r != i:
                f = m[r][i] / m[i][i]
                m[r] = [x - f * y for x, y in zip(m[r], m[i])]
    return [m[i][3] / m[i][i] for i in range(3)]
f = [0.0, 0.0, 1.0]  # the landmarks' plane normal (inverse iteration), towards +z
for _ in range(50):
    f = solve(cov, f); n = math.sqrt(sum(x * x for x in f)); f = [x / n for x in f]
if f[2] < 0: f = [-x for x in f]
out = [[v[i][k] - 0.2 * f[k] for k in range(3)] if 61 <= n <= 63 else i for n, i in enumerate(lm)]
json.dump({"ibug68": out}, open("lips_inside.landmarks.json", "w"))
PY
"$furrow" correspond "$ict/generic_neutral_mesh.obj" -l lips_inside.landmarks.json -o cut 2> cut.txt
cat cut.txt
grep -q "^mouth: closed in the mesh" cut.txt && [ -s cut.json ]
set +e
"$furrow" correspond "$ict/generic_neutral_mesh.obj" -l lips_inside.landmarks.json -o inside \
  --keep-closed-openings 2> inside.txt
rc=$?
set -e
cat inside.txt
[ "$rc" = 3 ] && grep -q "lips_inside.landmarks.json" inside.txt && grep -q "lips_" inside.txt &&
  grep -q -- "--force" inside.txt
[ ! -e inside.json ]
"$furrow" correspond "$ict/generic_neutral_mesh.obj" -l lips_inside.landmarks.json -o inside \
  --keep-closed-openings --force 2>&1 | tee inside_forced.txt
grep -q "warning" inside_forced.txt && [ -s inside.json ]
# Lee Perry-Smith closes its mouth over the inside of its head: traced again with it
# cut open, it passes (the lip patches took in the head's inside before: area 152 times the
# landmarks').
"$furrow" correspond "$lps/LPSHead_head_quads_mcguire.obj" -l lps.landmarks.json -o lps.atlas \
  2>&1 | tee lps_atlas.txt
grep -q "^mouth: closed in the mesh" lps_atlas.txt && ! grep -q "warning" lps_atlas.txt
echo "cli faces: ok"
