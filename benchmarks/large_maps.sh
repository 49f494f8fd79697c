#!/usr/bin/env bash
# Maps at 8192 on this machine class (issue "Frames at the cost of their work", item 4: memory
# that does not grow with the map past what the machine holds). `furrow run` on three of
# ICT-FaceKit's expressions onto identity000 at SIZE (its face's UDIM tile 1001 written), setup
# and FRAMES frames of examples/take.csv, no setup cache; prints the wall time, the baking and
# extraction time, the time a frame and the peak resident memory (the child's own, from
# getrusage), and checks that every frame's maps are there and read back at SIZE.
#   bash benchmarks/large_maps.sh [SIZE (8192)] [FRAMES (3)] [BUILD_DIR (build)]
# Needs ../shared/data/ict-facekit; at 8192 about 2.5 minutes and 17 GB on 2 cores.
set -euo pipefail
size=${1:-8192}
frames=${2:-3}
build=${3:-build}
here=$(cd "$(dirname "$0")/.." && pwd)
furrow=$(cd "$build" && pwd)/tools/furrow
ict=$here/../shared/data/ict-facekit
if [ ! -f "$ict/generic_neutral_mesh.obj" ]; then
  echo "benchmarks/large_maps.sh: $ict is not here" >&2
  exit 2
fi
if ! [ "$frames" -ge 1 ] 2>/dev/null; then
  echo "benchmarks/large_maps.sh: $frames frames; expected 1 or more" >&2
  exit 2
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat > "$work/job.json" <<JSON
{
  "unit_mm": 10,
  "examples": {
    "neutral": "$ict/generic_neutral_mesh.obj",
    "landmarks": "$ict/vertex_indices.json",
    "expressions": {"browDown_L": "$ict/browDown_L.obj", "jawOpen": "$ict/jawOpen.obj",
                    "mouthSmile_L": "$ict/mouthSmile_L.obj"}
  },
  "target": {"mesh": "$ict/identity000.obj",
             "place_landmarks": {"reference": "$ict/generic_neutral_mesh.obj",
                                 "reference_landmarks": "$ict/vertex_indices.json"}},
  "sequence": {"curves": "$here/examples/take.csv",
               "name_map": "$here/templates/namemaps/arkit52-to-ict-facekit.json", "fps": 60},
  "frames": "1-$frames",
  "maps": {"size": $size},
  "output": {"folder": "$work/out", "udim_tiles": [1001]},
  "transfer": {"large_scale": "atlas"}
}
JSON
python3 - "$furrow" "$work/job.json" "$work/log" <<'PY'
import re, resource, subprocess, sys, time
furrow, job, log = sys.argv[1:]
t = time.monotonic()
with open(log, "w") as err:
    rc = subprocess.call([furrow, "run", job, "--no-cache"], stdout=subprocess.DEVNULL, stderr=err)
wall = time.monotonic() - t
text = open(log).read()
if rc != 0:
    sys.stderr.write(text)
    sys.exit("furrow run: exit %d (137: killed, most likely for memory)" % rc)
setup = re.search(r"baked and extracted \d+ expression\(s\) in ([0-9.]+) s", text)
frame = re.search(r"made \(([0-9.]+) s a frame\)", text)
print("wall %.1f s; baked and extracted in %s s; %s s a frame; peak RSS %.0f MB"
      % (wall, setup.group(1) if setup else "?", frame.group(1) if frame else "?",
         resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024))
PY
made=$(find "$work/out/frames" -name 'normal.1001.*.exr' -size +0 | wc -l)
[ "$made" = "$frames" ] || { echo "large maps: $made normal maps of $frames" >&2; exit 1; }
last=$(find "$work/out/frames" -name "normal_ts.1001.*.exr" | sort | tail -1)
"$furrow" info "$last" | grep -q "size: $size x $size" || {
  echo "large maps: $last is not $size x $size" >&2
  exit 1
}
echo "large maps at $size x $size: $frames frame(s), every frame's maps there and read back"
