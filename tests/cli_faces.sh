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
"$furrow" correspond "$ict/generic_neutral_mesh.obj" -l "$ict/vertex_indices.json" -o neutral.atlas
"$furrow" correspond "$ict/identity000.obj" -l id0.landmarks.json -o id0.atlas 2>&1 | tee id0.txt
grep -q "flipped triangles 0;" id0.txt
"$furrow" correspond-error --mesh-a "$ict/generic_neutral_mesh.obj" --atlas-a neutral.atlas.obj \
  --mesh-b "$ict/identity000.obj" --correspondence-b id0.atlas.json
# Shared UVs: a face whose own UVs are the atlas (here the atlas OBJ itself) against itself.
"$furrow" correspond-error --mesh-a neutral.atlas.obj --atlas-a neutral.atlas.obj \
  --mesh-b neutral.atlas.obj --atlas-uvs-b | tee self.txt
grep -q "face region (all patches).*mean 0.00 mm" self.txt
"$furrow" landmarks "$ict/identity000.obj" -r "$ict/generic_neutral_mesh.obj" \
  --reference-landmarks "$ict/vertex_indices.json" -o id0b.landmarks.json 2> id0b.txt
grep -q "^confidence: rms" id0b.txt
"$furrow" correspond "$ict/jawOpen.obj" --correspondence neutral.atlas.json -o jaw.atlas
"$furrow" bake "$ict/identity000.obj" --correspondence id0.atlas.json -o id0.maps --size 256
"$furrow" landmarks "$lps/LPSHead_head_quads_mcguire.obj" -r "$ict/generic_neutral_mesh.obj" \
  --reference-landmarks "$ict/vertex_indices.json" -o lps.landmarks.json
"$furrow" bake "$lps/LPSHead_head_quads_mcguire.obj" -l lps.landmarks.json -o lps.maps --size 256 \
  --displacement "$lps/Infinite-Level_02_Disp_NoSmoothUV-4096.jpg" --displacement-scale 0.3 2>&1 | tee lps.txt
grep -q "0 triangles flipped" lps.txt
"$furrow" info lps.maps/regions.exr > /dev/null
"$furrow" resample lps.maps/normal.exr "$lps/LPSHead_head_quads_mcguire.obj" -l lps.landmarks.json \
  -o lps.normal.own-uv.exr --size 256
# Details from the ICT neutral and a smile (256 texels), transferred onto identity000.
"$furrow" bake "$ict/generic_neutral_mesh.obj" --correspondence neutral.atlas.json -o n.maps --size 256
"$furrow" bake "$ict/mouthSmile_L.obj" --correspondence neutral.atlas.json -o s.maps --size 256
mkdir -p details
"$furrow" extract --neutral-map n.maps/normal.exr -m smile=s.maps/normal.exr --mask n.maps/support.exr -o details
"$furrow" transfer -D smile=details/detail_smile.exr --neutral "$ict/generic_neutral_mesh.obj" \
  -e smile="$ict/mouthSmile_L.obj" --neutral-correspondence neutral.atlas.json -t "$ict/identity000.obj" \
  --target-landmarks id0.landmarks.json -w smile=1 -o smile.out --own-size 256
test -s smile.out/normal.exr && test -s smile.out/mesh.obj && test -s smile.out/normal_atlas.exr
# The smile's details on the mouth only.
"$furrow" transfer -D smile=details/detail_smile.exr --neutral "$ict/generic_neutral_mesh.obj" \
  -e smile="$ict/mouthSmile_L.obj" --neutral-correspondence neutral.atlas.json -t "$ict/identity000.obj" \
  --target-landmarks id0.landmarks.json -w smile=0 --region-weight mouth:smile=1 -o mouth.out --own-size 128
test -s mouth.out/normal.exr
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
echo "cli faces: ok"
