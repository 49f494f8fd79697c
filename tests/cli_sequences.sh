#!/usr/bin/env bash
# ctest cli.sequences_and_jobs: furrow run / animate end to end on ICT-FaceKit at a small size
# (a job from meshes, keyframes, the Live Link style CSV through the ARKit name map, a capture
# driving fitted weights; the examples' split into large scale and details, smoothed and given as
# coarse meshes, recorded in the detail files and replayed) and their error paths (exit codes and messages naming file and value,
# nothing half-written). Skipped (passing) where ../shared/data is absent.
set -euo pipefail
furrow=$1 data=$2 out=$3 src=$4
ict=$data/ict-facekit
if [ ! -f "$ict/generic_neutral_mesh.obj" ]; then echo "skipped: $data is not here"; exit 0; fi
rm -rf "$out" && mkdir -p "$out" && cd "$out"
cp "$src/examples/take.csv" take.csv
cat > job.json <<JSON
{
  "examples": {
    "neutral": "$ict/generic_neutral_mesh.obj",
    "landmarks": "$ict/vertex_indices.json",
    "expressions": {"mouthSmile_L": "$ict/mouthSmile_L.obj", "jawOpen": "$ict/jawOpen.obj",
                    "browInnerUp_L": "$ict/browInnerUp_L.obj"}
  },
  "target": {"mesh": "$ict/identity000.obj",
             "place_landmarks": {"reference": "$ict/generic_neutral_mesh.obj",
                                 "reference_landmarks": "$ict/vertex_indices.json"}},
  "sequence": {"curves": "take.csv", "name_map": "$src/templates/namemaps/arkit52-to-ict-facekit.json"},
  "frames": "1-100x33",
  "maps": {"size": 128},
  "output": {"folder": "run", "previews": true, "sheet": ["mouthSmile_L"]}
}
JSON
"$furrow" run job.json --trace run.trace.json --trace-picture run.trace.png > run.txt 2> run.err
cat run.txt
# The trace holds the host work around the device's (docs/performance.md "Traces"): the setup's
# stages on the host track, each frame and its writing on the host workers', beside the device
# tasks.
python3 - run.trace.json <<'PY'
import json, sys
events = json.load(open(sys.argv[1]))["traceEvents"]
tracks = {e["tid"]: e["args"]["name"] for e in events if e["ph"] == "M"}
spans = {e["name"]: tracks[e["tid"]] for e in events if e["ph"] == "X"}
for name in ["setup", "correspond the target", "extract the details",
             "transfer the shapes", "load the sequence"]:
    assert spans.get(name) == "host main", (name, spans.get(name))
# The examples are baked and extracted one at a time (pipeline::bake_and_extract).
for name in ["bake the neutral", "bake 'jawOpen'", "extract 'jawOpen'"]:
    assert spans.get(name) == "host main", (name, spans.get(name))
# The take is one graph: each frame and its writing are host tasks, and each frame's compute
# one graph of its own inside (pipeline/frame_graph.hpp): its device tasks on the device track,
# its host tasks on the host workers' (the preview sheet's frames come after, on the host track).
for name in ["frame 1", "write frame 100", "bind the target", "the atlas rotation goes",
             "tile 1001's normal map to file", "tile 1007's tangent-space map to file"]:
    on = {tracks[e["tid"]] for e in events if e["ph"] == "X" and e["name"] == name}
    assert any(t.startswith("host worker") for t in on), (name, on)
for name in ["gather the normals", "resample into the own UVs", "the own normals turned by the details",
             "the tangent-space map"]:
    on = {tracks[e["tid"]] for e in events if e["ph"] == "X" and e["name"] == name}
    assert any(t.startswith("device") for t in on), (name, on)
# A frame's tasks lie inside the frame; the target is bound once, by the first transfer that
# needs it, and no frame corresponds or bakes it again (docs/method.md 4.2).
def inside(name, outer):
    e = next(e for e in events if e["ph"] == "X" and e["name"] == name)
    o = next(e for e in events if e["ph"] == "X" and e["name"] == outer)
    assert o["ts"] <= e["ts"] and e["ts"] + e["dur"] <= o["ts"] + o["dur"] + 1, (o, e)
def inside_a_frame(name):
    frames = [e for e in events if e["ph"] == "X" and e["name"].split(" ")[0] == "frame"
              and e["name"].split(" ")[-1].isdigit() and len(e["name"].split(" ")) == 2]
    found = [e for e in events if e["ph"] == "X" and e["name"] == name]
    assert found, name
    for e in found:
        assert any(o["ts"] <= e["ts"] and e["ts"] + e["dur"] <= o["ts"] + o["dur"] + 1
                   for o in frames), (name, e)
    return len(found)
# Frame 1 turns its own normals (none at rest: the turning copies them) inside its compute (the
# preview sheet's frames, outside the take's, have a host span of that name too).
o = next(e for e in events if e["ph"] == "X" and e["name"] == "frame 1")
assert any(e["ph"] == "X" and e["name"] == "the own normals turned by the details"
           and o["ts"] <= e["ts"] and e["ts"] + e["dur"] <= o["ts"] + o["dur"] + 1
           for e in events), o
names = [e["name"] for e in events if e["ph"] == "X"]
assert names.count("bind the target") == 1, names.count("bind the target")
# The atlas's rotation only in the frames with details (a frame at weight 0 is the
# own normals: docs/method.md 4.2); each inside its frame.
with_details = sum(1 for f in ["0001", "0034", "0067", "0100"]
                   if any(w != 0 for w in json.load(open("run/frames/frame.%s.json" % f))["weights"]))
assert 1 <= with_details < 4, with_details  # frame 1 at rest
assert inside_a_frame("the atlas rotation goes") == with_details, with_details
assert "correspond the deformed target" not in names and "bake the deformed target" not in names
assert any(t.startswith("device") for t in tracks.values()), tracks
PY
test -s run.trace.png && grep -q "^trace picture: run.trace.png" run.err
grep -q "drive no expression" run.err                   # one warning for the unmapped columns
# identity000's UVs span 7 UDIM tiles: its own-UV maps are written per tile, said once.
grep -q "has UVs in 7 UDIM tiles (1001 to 1007): the own-UV maps are written per tile" run.err
[ "$(grep -c "warning" run.err)" = 1 ]
for f in 0001 0034 0067 0100; do
  for tile in 1001 1002 1003 1004 1005 1006 1007; do
    test -s run/frames/normal.$tile.$f.exr && test -s run/frames/normal_ts.$tile.$f.exr
  done
  test -s run/frames/mesh.$f.obj && [ ! -e run/frames/normal.$f.exr ]
done
"$furrow" info run/frames/normal_ts.1004.0034.exr | grep -q "furrow.udim.*1004"
test -s run/sheet.png && test -s run/details/detail_jawOpen.exr && test -s run/target.atlas.json
# The split (docs/method.md 4.1): the log says per example how far smoothing turns its normals,
# and the detail files record the large scale they were taken against.
[ "$(grep -c "^furrow run:   '" run.err)" = 3 ] && grep -q "^furrow run:   the neutral: mean" run.err
"$furrow" info run/details/detail_jawOpen.exr | grep -q "furrow.large_scale = diffusion sigma="
# Coarse meshes given beside the detailed ones (here the same meshes, as a capture's tracked ones).
cat > coarse.json <<JSON
{
  "examples": {
    "neutral": "$ict/generic_neutral_mesh.obj", "correspondence": "run/neutral.atlas.json",
    "expressions": {"mouthSmile_L": "$ict/mouthSmile_L.obj", "jawOpen": "$ict/jawOpen.obj"},
    "coarse": {"neutral": "$ict/generic_neutral_mesh.obj", "mouthSmile_L": "$ict/mouthSmile_L.obj",
               "jawOpen": "$ict/jawOpen.obj"}
  },
  "target": {"mesh": "$ict/identity000.obj", "correspondence": "run/target.atlas.json"},
  "sequence": {"weights": {"jawOpen": 1}},
  "maps": {"size": 128},
  "output": {"folder": "coarse"}
}
JSON
"$furrow" run coarse.json > /dev/null 2> coarse.err
"$furrow" info coarse/details/detail_jawOpen.exr | grep -q "furrow.large_scale = given coarse meshes"
test -s coarse/frames/normal.1001.0001.exr
# output.udim_tiles: the tiles written, here the face's and one other; names keep their tile.
sed 's|"folder": "coarse"|"folder": "two_tiles", "udim_tiles": [1004, 1001]|' coarse.json > two_tiles.json
"$furrow" run two_tiles.json > /dev/null 2> two_tiles.err
grep -q "written per tile (normal.TILE.NNNN.exr), of tiles 1001, 1004 (output.udim_tiles)" two_tiles.err
[ "$(ls two_tiles/frames | grep -c '^normal')" = 4 ]  # normal and normal_ts of 1001 and 1004
test -s two_tiles/frames/normal.1001.0001.exr && test -s two_tiles/frames/normal_ts.1004.0001.exr
[ "$(wc -l < run/frames/weights.csv)" = 5 ]
# The same examples, by detail files and correspondences, through animate with keyframes.
common=(-D mouthSmile_L=run/details/detail_mouthSmile_L.exr -D jawOpen=run/details/detail_jawOpen.exr
  -D browInnerUp_L=run/details/detail_browInnerUp_L.exr --neutral "$ict/generic_neutral_mesh.obj"
  -e mouthSmile_L="$ict/mouthSmile_L.obj" -e jawOpen="$ict/jawOpen.obj" -e browInnerUp_L="$ict/browInnerUp_L.obj"
  --neutral-correspondence run/neutral.atlas.json -t "$ict/identity000.obj" --target-correspondence run/target.atlas.json)
cat > keys.json <<'JSON'
{"fps": 24, "keyframes": [{"frame": 1, "weights": {}}, {"frame": 5, "weights": {"jawOpen": 1}},
 {"frame": 9, "weights": {"mouthSmile_L": 1}, "regions": {"brow": {"browInnerUp_L": 1}}}]}
JSON
"$furrow" animate "${common[@]}" --keyframes keys.json --frames 1-9x4 --green y- --tangents bind-pose -o keyed
test -s keyed/normal.1001.0005.exr && test -s keyed/mesh.0009.obj && [ ! -e keyed/normal.1001.0002.exr ]
"$furrow" info keyed/normal_ts.1001.0005.exr > keyed.info
"$furrow" animate "${common[@]}" --keyframes keys.json --frames 5 --udim-tiles 1001 --compression rle -o one_tile 2> /dev/null
[ "$(ls one_tile | grep -c '^normal')" = 2 ] && test -s one_tile/normal_ts.1001.0005.exr
"$furrow" info one_tile/normal.1001.0005.exr | grep -q "compression.*rle"
# zlib's level for zip: level 1 writes no fewer bytes than the default level, the same pixels
# ("furrow info"'s ranges the same).
"$furrow" animate "${common[@]}" --keyframes keys.json --frames 5 --udim-tiles 1001 --zip-level 1 -o fast_zip 2> /dev/null
"$furrow" animate "${common[@]}" --keyframes keys.json --frames 5 --udim-tiles 1001 -o default_zip 2> /dev/null
[ "$(stat -c %s fast_zip/normal.1001.0005.exr)" -ge "$(stat -c %s default_zip/normal.1001.0005.exr)" ]
diff <("$furrow" info fast_zip/normal.1001.0005.exr | grep -v -e compression -e bytes -e fast_zip) \
  <("$furrow" info default_zip/normal.1001.0005.exr | grep -v -e compression -e bytes -e default_zip)
grep -q "furrow.tangents = bind-pose" keyed.info && grep -q "MikkTSpace of the bind pose" keyed.info
grep -q "^frame,mouthSmile_L,jawOpen,browInnerUp_L,brow:mouthSmile_L" keyed/weights.csv
# Two devices of one kind (PoCL's two CPU devices): the frames spread over them, each wholly on
# one, and the files are the bytes one device writes.
POCL_DEVICES="pthread pthread" "$furrow" animate "${common[@]}" --keyframes keys.json --frames 1-9x4 \
  --green y- --tangents bind-pose -d all --summary -o keyed2 2> keyed2.err > /dev/null
grep -q "device 1 busy [1-9]" keyed2.err
for f in keyed/*; do cmp "$f" "keyed2/${f#keyed/}"; done
# A capture: the keyed meshes as a coarse performance; the fitted weights give the keys back.
"$furrow" animate "${common[@]}" --capture 'keyed/mesh.####.obj' -o captured
python3 - <<'PY'
import csv
a = {r[0]: r for r in csv.reader(open("keyed/weights.csv"))}
b = {r[0]: r for r in csv.reader(open("captured/weights.csv"))}
assert sorted(b) == sorted(a), (sorted(a), sorted(b))
worst = max(abs(float(x) - float(y)) for f in a if f != "frame" for x, y in zip(a[f][1:4], b[f][1:4]))
print("capture: fitted weights within %.2e of the keyed ones" % worst)
assert worst < 1e-3, worst
PY
# Smoothed, a capture frame's weights are those of the whole take, made alone or with others
# (its neighbours within the smoothing's reach are fitted for it).
"$furrow" animate "${common[@]}" --capture 'keyed/mesh.####.obj' --smooth 1 --udim-tiles 1001 -o smoothed_all > /dev/null 2>&1
"$furrow" animate "${common[@]}" --capture 'keyed/mesh.####.obj' --smooth 1 --udim-tiles 1001 --frames 5 -o smoothed_one > /dev/null 2>&1
[ "$(grep '^5,' smoothed_one/weights.csv)" = "$(grep '^5,' smoothed_all/weights.csv)" ]
[ "$(grep '^5,' smoothed_one/weights.csv)" != "$(grep '^5,' captured/weights.csv)" ]
cmp smoothed_one/normal.1001.0005.exr smoothed_all/normal.1001.0005.exr
[ "$(ls smoothed_one | grep -c '^mesh')" = 1 ]

# A target whose own UVs are the atlas (furrow correspond's OBJ): --target-atlas-uvs.
"$furrow" correspond "$ict/identity000.obj" --correspondence run/target.atlas.json -o id0.atlas > /dev/null
uvs=("${common[@]:0:${#common[@]}-4}")  # without -t and --target-correspondence
[ "${common[${#common[@]}-4]}" = -t ]
"$furrow" transfer "${uvs[@]}" -t id0.atlas.obj --target-atlas-uvs -w jawOpen=1 -o by_uvs > /dev/null
test -s by_uvs/normal.1001.exr && test -s by_uvs/normal.1007.exr

# Bad input: one clear message, the documented exit code, nothing half-written.
expect() {  # expect CODE TEXT command...
  local code=$1 text=$2; shift 2
  set +e; "$@" > /dev/null 2> err.txt; local rc=$?; set -e
  if [ "$rc" != "$code" ] || ! grep -qF -- "$text" err.txt; then
    echo "expected exit $code and \"$text\" from: $*"; echo "got exit $rc:"; cat err.txt; exit 1
  fi
}
sed 's|"folder": "coarse"|"folder": "bad_tiles", "udim_tiles": [1001, 1009]|' coarse.json > bad_tiles.json
expect 3 "output.udim_tiles has 1009, which is not a UDIM tile of the target" "$furrow" run bad_tiles.json
expect 3 "its tiles: 1001, 1002, 1003, 1004, 1005, 1006, 1007" "$furrow" run bad_tiles.json
sed 's|"folder": "coarse"|"folder": "bad_tiles", "udim_tiles": [1000]|' coarse.json > bad_tiles.json
expect 3 "output.udim_tiles has 1000, expected UDIM tile numbers (1001 to 1999)" "$furrow" run bad_tiles.json
[ ! -e bad_tiles/frames ]
expect 2 "--udim-tiles: UDIM tiles '1001;1002', expected all or tile numbers" "$furrow" run coarse.json --udim-tiles "1001;1002"
expect 3 "output.udim_tiles has 1011, which is not a UDIM tile" "$furrow" run coarse.json --udim-tiles 1011
# A target without UVs has its maps in the atlas layout, which has no tiles: a tile list is
# refused, not ignored.
python3 - "$ict/identity000.obj" id0_no_uvs.obj <<'PY'
import sys
out = open(sys.argv[2], "w")
for line in open(sys.argv[1]):
    if line.startswith("v "):
        out.write(line)
    elif line.startswith("f "):
        out.write("f " + " ".join(c.split("/")[0] for c in line.split()[1:]) + "\n")
PY
sed "s|\"mesh\": \"$ict/identity000.obj\"|\"mesh\": \"id0_no_uvs.obj\"|; s|\"folder\": \"coarse\"|\"folder\": \"no_uvs\", \"udim_tiles\": [1001]|" coarse.json > no_uvs.json
expect 3 "has no UVs: its normal maps are written in furrow's atlas layout, which has no UDIM tiles" "$furrow" run no_uvs.json
expect 3 "--udim-tiles asks for tiles 1001, but the target" "$furrow" animate "${common[@]:0:${#common[@]}-4}" \
  -t id0_no_uvs.obj --target-correspondence run/target.atlas.json --keyframes keys.json --udim-tiles 1001 -o no_uvs_animate
[ ! -e no_uvs/frames ] && [ ! -e no_uvs_animate ]
# An input named as a frame's file in the frames folder would be replaced by it: refused
# before any work, the input untouched.
mkdir -p in_frames/frames && cp "$ict/identity000.obj" in_frames/frames/mesh.0001.obj
sed "s|\"mesh\": \"$ict/identity000.obj\"|\"mesh\": \"in_frames/frames/mesh.0001.obj\"|; s|\"folder\": \"coarse\"|\"folder\": \"in_frames\"|" coarse.json > in_frames.json
expect 3 "in_frames.json': target.mesh" "$furrow" run in_frames.json
expect 3 "is in the folder the frames are written to" "$furrow" run in_frames.json
cmp in_frames/frames/mesh.0001.obj "$ict/identity000.obj" && [ ! -e in_frames/frames/normal.1001.0001.exr ]
expect 2 'tangent basis "rest"' "$furrow" run coarse.json --tangents rest
# run takes --tangents and --previews over the job's output keys (docs/cli.md).
"$furrow" run coarse.json --tangents bind-pose --previews --udim-tiles 1001 > /dev/null 2>&1
test -s coarse/frames/shaded.1001.0001.png
"$furrow" info coarse/frames/normal_ts.1001.0001.exr | grep -q "furrow.tangents = bind-pose"
expect 2 "--compression: EXR compression 'dwaa' is lossy, expected one exact" "$furrow" run coarse.json --compression dwaa
sed 's|"folder": "coarse"|"folder": "bad_codec", "compression": "b44"|' coarse.json > bad_codec.json
expect 3 "output.compression EXR compression 'b44' is lossy" "$furrow" run bad_codec.json
expect 2 "--zip-level: zip level 0, expected 1 (fastest) to 9" "$furrow" run coarse.json --zip-level 0
expect 2 "--zip-level: zip level 3 is for the zip and zips codecs, not rle" "$furrow" run coarse.json --zip-level 3 --compression rle
sed 's|"folder": "coarse"|"folder": "bad_level", "zip_level": 12|' coarse.json > bad_level.json
expect 3 "output.zip_level is 12, expected 1 (fastest) to 9" "$furrow" run bad_level.json
sed 's|"folder": "coarse"|"folder": "bad_level", "compression": "piz", "zip_level": 2|' coarse.json > bad_level.json
expect 3 "output.zip_level zip level 2 is for the zip and zips codecs, not piz" "$furrow" run bad_level.json
expect 2 "--zip-level: zip level 1 is for the zip and zips codecs, not rle" "$furrow" animate "${common[@]}" --keyframes keys.json --frames 5 --compression rle --zip-level 1 -o bad_level
[ ! -e bad_level ]
sed 's|"jawOpen": "|"x/../../../jawOpen": "|' job.json > bad_name.json
expect 3 'examples.expressions has the name "x/../../../jawOpen": a name may hold only letters' "$furrow" run bad_name.json
[ ! -e ../jawOpen.exr ] && [ ! -e ../../jawOpen.exr ]
sed 's|"take.csv"|"missing.csv"|' job.json > bad_path.json
expect 3 "sequence.curves names" "$furrow" run bad_path.json
sed 's|"frames": "1-100x33"|"frame": "1-100x33"|' job.json > bad_key.json
expect 3 '"frame" is not a known key' "$furrow" run bad_key.json
# A key given twice is refused, not the last taken (job files, keyframes, name maps, manifests).
sed 's|"maps": {"size": 128}|"maps": {"size": 128, "size": 64}|' job.json > twice.json
expect 3 'the key "size" is given twice in one object' "$furrow" run twice.json
printf '{"keyframes": [{"frame": 1, "weights": {"jawOpen": 1, "jawOpen": 0}}]}' > twice_keys.json
expect 3 'the key "jawOpen" is given twice' "$furrow" animate "${common[@]}" --keyframes twice_keys.json -o bad21
sed 's|"frames": "1-100x33"|"frames": "9-1"|' job.json > bad_range.json
expect 3 "frames is bad" "$furrow" run bad_range.json
sed 's|"examples": {|"examples": {"split": "blur",|' job.json > bad_split.json
expect 3 "examples.split is 'blur', expected auto, smooth or off" "$furrow" run bad_split.json
expect 2 "--split: 'blur', expected auto, smooth or off" "$furrow" run job.json --split blur
expect 2 "--coarse-expression needs --coarse-neutral" "$furrow" transfer "${common[@]}" \
  --coarse-expression jawOpen="$ict/jawOpen.obj" -w jawOpen=1 -o bad8
expect 3 "was not extracted against them" "$furrow" transfer "${common[@]}" \
  --coarse-neutral "$ict/generic_neutral_mesh.obj" --coarse-expression jawOpen="$ict/jawOpen.obj" \
  --coarse-expression mouthSmile_L="$ict/mouthSmile_L.obj" --coarse-expression browInnerUp_L="$ict/browInnerUp_L.obj" \
  -w jawOpen=1 -o bad9
printf 'JawOpen,BrowInnerUp,JawOpen\n0.5,0,0.5\n' > twice.csv
expect 3 "the header names column 'JawOpen' twice (columns 1 and 3)" "$furrow" animate "${common[@]}" --curves twice.csv -o bad23
printf 'JawOpen,BrowInnerUp\n' > empty.csv
expect 3 "no frames" "$furrow" animate "${common[@]}" --curves empty.csv -o bad1
printf 'JawOpen\n0.5\nlots\n' > nan.csv
expect 3 'line 3 column '"'"'JawOpen'"'"' is "lots"' "$furrow" animate "${common[@]}" --curves nan.csv -o bad2
printf '{"keyframes": [{"frame": 1, "weights": {"grin": 1}}]}' > grin.json
expect 3 "'grin'" "$furrow" animate "${common[@]}" --keyframes grin.json -o bad3
expect 2 'frame range "5-1"' "$furrow" animate "${common[@]}" --keyframes keys.json --frames 5-1 -o bad4
expect 2 "exactly one of --keyframes" "$furrow" animate "${common[@]}" -o bad5
expect 2 'tangent basis "rest"' "$furrow" animate "${common[@]}" --keyframes keys.json --tangents rest -o bad12
expect 2 "chooses device 0 twice" "$furrow" animate "${common[@]}" --keyframes keys.json -d 0,0 -o bad14
expect 2 "--frames-in-flight 0, expected 1 or more" "$furrow" animate "${common[@]}" --keyframes keys.json --frames-in-flight 0 -o bad13
expect 2 "give exactly one of --target-landmarks, --target-correspondence and --target-atlas-uvs" \
  "$furrow" transfer "${common[@]}" --target-atlas-uvs -w jawOpen=1 -o bad11
# Detail maps of another size are refused, naming the file.
mkdir -p small && "$furrow" bake "$ict/generic_neutral_mesh.obj" --correspondence run/neutral.atlas.json -o small/n --size 64 > /dev/null
"$furrow" bake "$ict/jawOpen.obj" --correspondence run/neutral.atlas.json -o small/j --size 64 > /dev/null
"$furrow" extract --neutral-map small/n/normal.exr -m jawOpen=small/j/normal.exr --mask small/n/support.exr -o small > /dev/null
expect 3 "small/detail_jawOpen.exr' has another size" "$furrow" transfer -D mouthSmile_L=run/details/detail_mouthSmile_L.exr \
  -D jawOpen=small/detail_jawOpen.exr --neutral "$ict/generic_neutral_mesh.obj" -e mouthSmile_L="$ict/mouthSmile_L.obj" \
  -e jawOpen="$ict/jawOpen.obj" --neutral-correspondence run/neutral.atlas.json -t "$ict/identity000.obj" \
  --target-correspondence run/target.atlas.json -w jawOpen=1 -o bad6
# Detail files taken against different large scales are refused, naming both.
mkdir -p plain && "$furrow" bake "$ict/generic_neutral_mesh.obj" --correspondence run/neutral.atlas.json -o plain/n --size 128 > /dev/null
"$furrow" bake "$ict/jawOpen.obj" --correspondence run/neutral.atlas.json -o plain/j --size 128 > /dev/null
"$furrow" extract --neutral-map plain/n/normal.exr -m jawOpen=plain/j/normal.exr --mask plain/n/support.exr -o plain > /dev/null
expect 3 "plain/detail_jawOpen.exr' was extracted against another large scale (none)" "$furrow" transfer \
  -D mouthSmile_L=run/details/detail_mouthSmile_L.exr -D jawOpen=plain/detail_jawOpen.exr \
  --neutral "$ict/generic_neutral_mesh.obj" -e mouthSmile_L="$ict/mouthSmile_L.obj" -e jawOpen="$ict/jawOpen.obj" \
  --neutral-correspondence run/neutral.atlas.json -t "$ict/identity000.obj" \
  --target-correspondence run/target.atlas.json -w jawOpen=1 -o bad10
# Refused before any work (found by a new user): a tile the target has not, a size out of range,
# a gain per scale unlike the details' (named by its option), a still's input under a name of its
# outputs in its folder, a threshold outside a confidence, a mask of several channels, a sigma
# wider than the maps.
expect 3 "--udim-tiles has 1009, which is not a UDIM tile of the target" "$furrow" transfer "${common[@]}" -w jawOpen=1 --udim-tiles 1009 -o bad15
expect 2 "--own-size 3: expected 0 (the details' size) or 16..16384" "$furrow" transfer "${common[@]}" -w jawOpen=1 --own-size 3 -o bad16
expect 3 "furrow transfer: error: --gain has 2 values, expected one per scale" "$furrow" transfer "${common[@]}" -w jawOpen=1 --gain 1,1 -o bad17
mkdir -p still && cp "$ict/identity000.obj" still/mesh.obj
expect 3 "the target mesh 'still/mesh.obj' is in the output folder" "$furrow" transfer "${common[@]/$ict\/identity000.obj/still/mesh.obj}" -w jawOpen=1 -o still
[ "$(ls still)" = mesh.obj ] && cmp still/mesh.obj "$ict/identity000.obj"
# A bake's off-surface texels (zero normals) are no surface, not bad normals: no warning without
# a mask; the log lines carry the command's prefix.
"$furrow" extract --neutral-map small/n/normal.exr -m jawOpen=small/j/normal.exr -o nomask > /dev/null 2> nomask.err
! grep -q warning nomask.err && grep -q "^furrow extract: small/n/normal.exr and 1 expression(s) on" nomask.err
expect 2 "--threshold 2: expected a confidence from 0 to 1" "$furrow" extract --neutral-map small/n/normal.exr -m jawOpen=small/j/normal.exr --threshold 2 -o bad18
expect 3 "the mask small/n/normal.exr has 3 channels; expected 1" "$furrow" extract --neutral-map small/n/normal.exr -m jawOpen=small/j/normal.exr --mask small/n/normal.exr -o bad19
expect 2 "sigma 300 texels, expected above 0 and at most the maps' size (64 x 64)" "$furrow" extract --neutral-map small/n/normal.exr -m jawOpen=small/j/normal.exr --sigmas 1,3,300 -o bad20
# An output folder that cannot be made (a name too long, a file) is an output error, exit 5.
expect 5 "cannot create the folder '$(printf 'a%.0s' {1..300})': File name too long" "$furrow" transfer "${common[@]}" -w jawOpen=1 -o "$(printf 'a%.0s' {1..300})"
touch a_file && expect 5 "cannot create the folder 'a_file': it is a file, not a folder" "$furrow" transfer "${common[@]}" -w jawOpen=1 -o a_file
# The curves' frame rate goes with curves alone (it would change nothing elsewhere).
expect 2 "--curve-fps goes with --curves" "$furrow" animate "${common[@]}" --keyframes keys.json --curve-fps 30 -o bad22
printf '{"keyframes": [{"frame": 1, "weights": {}}]}' > one_key.json
sed 's|"sequence": {[^}]*},|"sequence": {"keyframes": "one_key.json", "fps": 30},|' job.json > kf_fps.json
expect 3 'sequence.fps goes with "curves"' "$furrow" run kf_fps.json
# An expression of another topology than the neutral's is named with both files.
expect 3 "-e jawOpen '$data/mediapipe/canonical_face_model.obj' has 468 vertices" "$furrow" transfer "${common[@]/$ict\/jawOpen.obj/$data/mediapipe/canonical_face_model.obj}" -w jawOpen=1 -o bad24
# A job's weights are one frame, frame 1: another frame asked for is refused, not left out.
sed 's|"sequence": {[^}]*},|"sequence": {"weights": {"jawOpen": 1}},|; s|"frames": "1-100x33",||' job.json > weights.json
expect 3 "frame 5 is not in the sequence (job weights: frames 1)" "$furrow" run weights.json --frames 5
# A landmark file of another template.
sed 's|"template": "face68"|"template": "face51"|' run/target.landmarks.json > other.landmarks.json
expect 3 "face51" "$furrow" correspond "$ict/identity000.obj" -l other.landmarks.json -o bad7
for d in bad1 bad2 bad3 bad4 bad5 bad6 bad8 bad9 bad10 bad11 bad14 bad15 bad16 bad17 bad18 bad19 bad20 bad21 bad22 bad23 bad24; do [ ! -e "$d" ] || [ -z "$(ls -A "$d")" ]; done
[ -z "$(find . -name '*.tmp*' -o -name '.furrow-*' -o -name '*.furrow-tmp.*')" ]
echo "cli sequences: ok"
