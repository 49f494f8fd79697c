#!/usr/bin/env bash
# A long take: memory that does not grow with the take (issue "Frames at the cost of their
# work", item 4). `furrow run` on ICT-FaceKit (2 expressions keyed over the take onto
# identity000) at a small map, first over an eighth of the frames, then over all of them; each
# run's peak resident memory and wall time, the growth per frame between the two, and a check
# that every frame's files are there and whole (the last frame's maps read back).
#   bash benchmarks/long_take.sh [FRAMES (8192)] [SIZE (64)] [BUILD_DIR (build)]
# Needs ../shared/data/ict-facekit; about 0.06 s a frame at 64 on 2 cores.
set -euo pipefail
frames=${1:-8192}
size=${2:-64}
build=${3:-build}
here=$(cd "$(dirname "$0")/.." && pwd)
furrow=$(cd "$build" && pwd)/tools/furrow
ict=$here/../shared/data/ict-facekit
if [ ! -f "$ict/generic_neutral_mesh.obj" ]; then
  echo "benchmarks/long_take.sh: $ict is not here" >&2
  exit 2
fi
if [ "$frames" -lt 8 ]; then
  echo "benchmarks/long_take.sh: $frames frames; expected 8 or more" >&2
  exit 2
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
half=$((frames / 2))
cat > keys.json <<JSON
{"fps": 30, "keyframes": [{"frame": 1, "weights": {}}, {"frame": $half, "weights": {"jawOpen": 1}},
 {"frame": $frames, "weights": {"mouthSmile_L": 1}}]}
JSON
job() {  # job FRAMES FOLDER
  cat <<JSON
{
  "examples": {
    "neutral": "$ict/generic_neutral_mesh.obj",
    "landmarks": "$ict/vertex_indices.json",
    "expressions": {"mouthSmile_L": "$ict/mouthSmile_L.obj", "jawOpen": "$ict/jawOpen.obj"}
  },
  "target": {"mesh": "$ict/identity000.obj",
             "place_landmarks": {"reference": "$ict/generic_neutral_mesh.obj",
                                 "reference_landmarks": "$ict/vertex_indices.json"}},
  "sequence": {"keyframes": "keys.json"},
  "frames": "1-$1",
  "maps": {"size": $size},
  "output": {"folder": "$2"}
}
JSON
}
# Runs a job, printing "wall_s peak_rss_mb" (the child's own peak, from getrusage).
measure() {
  python3 - "$furrow" "$1" <<'PY'
import resource, subprocess, sys, time
t = time.monotonic()
with open(sys.argv[2] + ".err", "w") as err:
    rc = subprocess.call([sys.argv[1], "run", sys.argv[2]], stdout=subprocess.DEVNULL, stderr=err)
wall = time.monotonic() - t
if rc != 0:
    sys.stderr.write(open(sys.argv[2] + ".err").read())
    sys.exit("furrow run %s: exit %d" % (sys.argv[2], rc))
print("%.1f %.0f" % (wall, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024))
PY
}
eighth=$((frames / 8))
job "$eighth" short > short.json
job "$frames" long > long.json
read -r short_wall short_rss < <(measure short.json)
read -r long_wall long_rss < <(measure long.json)
# Every frame whole: three files each, the weights' rows, the last frame's maps readable.
made=$(find long/frames -name 'normal.1001.*.exr' -size +0 | wc -l)  # identity000: a map per UDIM tile
[ "$made" = "$frames" ] || { echo "long take: $made normal maps of $frames" >&2; exit 1; }
[ "$(find long/frames -name 'mesh.*.obj' -size +0 | wc -l)" = "$frames" ]
[ "$(wc -l < long/frames/weights.csv)" = $((frames + 1)) ]
last=$(find long/frames -name "normal_ts.1001.*$frames.exr" | head -1)
"$furrow" info "$last" > /dev/null
[ -z "$(find long -name '*.tmp*' -o -name '*.furrow-tmp.*')" ]
python3 - "$frames" "$eighth" "$size" "$short_wall" "$short_rss" "$long_wall" "$long_rss" <<'PY'
import sys
frames, eighth, size = int(sys.argv[1]), int(sys.argv[2]), int(sys.argv[3])
sw, sr, lw, lr = map(float, sys.argv[4:])
print("long take at %d x %d: ICT-FaceKit, 2 expressions keyed onto identity000" % (size, size))
print("| frames | wall s | s a frame (with the setup) | peak RSS MB |")
print("| --- | --- | --- | --- |")
print("| %d | %.1f | %.3f | %.0f |" % (eighth, sw, sw / eighth, sr))
print("| %d | %.1f | %.3f | %.0f |" % (frames, lw, lw / frames, lr))
growth = (lr - sr) * 1024 / (frames - eighth)
print("peak RSS growth: %.1f kB a frame over the last %d frames; every frame's files whole"
      % (growth, frames - eighth))
PY
