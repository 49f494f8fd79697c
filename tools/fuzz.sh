#!/usr/bin/env bash
# Runs furrow's libFuzzer targets (tests/fuzz, README "Fuzzing") from their seed corpora.
#
#   bash tools/fuzz.sh [--build DIR] [--seconds S | --runs N] [--jobs J] [TARGET...]
#
# DIR is a build with FURROW_FUZZ=ON (default build-clang, as .ci/run makes it); S seconds of
# each target (default 10: the CI smoke run) or N executions (the long run: --runs 1000000).
# Without TARGETs, every target the build has. Each run keeps what it found new in
# DIR/fuzz/corpus/TARGET, writes any crashing input to DIR/fuzz/artifacts/, and prints one line:
#   fuzz TARGET: N executions in S s (E/s), 0 crashes
# An input that crashes, leaks, takes over 10 s, or makes the process use over 2 GB, fails the
# run (exit 1), with the input's path in the log.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build-clang
limit=(-max_total_time=10)
targets=()
while [ $# -gt 0 ]; do
  case $1 in
    --build) build=$(cd "$2" && pwd); shift 2 ;;
    --seconds) limit=(-max_total_time="$2"); shift 2 ;;
    --runs) limit=(-runs="$2"); shift 2 ;;
    -h|--help) sed -n 2,13p "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
fuzz_bin=$build/tests/fuzz
if [ ! -x "$fuzz_bin/make_fuzz_seeds" ]; then
  echo "fuzz.sh: no fuzz targets in $build (configure it with -DFURROW_FUZZ=ON, README \"Fuzzing\")" >&2
  exit 2
fi
if [ ${#targets[@]} -eq 0 ]; then
  for f in "$fuzz_bin"/fuzz_*; do targets+=("${f##*/fuzz_}"); done
fi

# Seeds: the committed text ones, the binary ones make_fuzz_seeds writes, and the small real
# files of ../shared/data and the examples.
work=$build/fuzz
seeds=$work/seeds
mkdir -p "$work/artifacts"
[ -f "$seeds/.made" ] || { "$fuzz_bin/make_fuzz_seeds" "$seeds" && touch "$seeds/.made"; }
data=$root/../shared/data
# Inputs up to 64 kB, images up to 16 kB: with the targets' lowered limits every input then runs
# in about a millisecond.
max_len() { case $1 in exr|detail_file|image) echo 16384 ;; *) echo 65536 ;; esac; }
add_seeds() {  # target, files...
  local t=$1; shift
  mkdir -p "$seeds/$t"
  for f in "$@"; do
    [ -f "$f" ] && [ "$(stat -c %s "$f")" -le "$(max_len "$t")" ] && cp -f "$f" "$seeds/$t/" || true
  done
}
shopt -s nullglob
add_seeds obj "$data"/mediapipe/*.obj
add_seeds exr "$data"/exr/*.exr "$data"/exr/*/*.exr
add_seeds image "$data"/*/*.png "$data"/*/*.jpg
add_seeds job "$root"/examples/ict-to-*.json "$root"/examples/jerry.json "$root"/examples/ict-capture.json
add_seeds keyframes "$root"/examples/*-keyframes.json
add_seeds landmarks "$root"/examples/*.landmarks.json "$root"/tests/data/*.landmarks.json
add_seeds face_template "$root"/templates/*.json
add_seeds name_map "$root"/templates/namemaps/*.json
add_seeds weight_curves "$root"/examples/*.csv

status=0
for t in "${targets[@]}"; do
  exe=$fuzz_bin/fuzz_$t
  [ -x "$exe" ] || { echo "fuzz.sh: no target $t in $fuzz_bin" >&2; exit 2; }
  mkdir -p "$work/corpus/$t"
  log=$work/$t.log
  dirs=("$work/corpus/$t")
  [ -d "$root/tests/fuzz/seeds/$t" ] && dirs+=("$root/tests/fuzz/seeds/$t")
  [ -d "$seeds/$t" ] && dirs+=("$seeds/$t")
  start=$(date +%s.%N)
  # 2 GB and 10 s an input (README "Fuzzing").
  if LSAN_OPTIONS="suppressions=$root/tools/lsan.supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}" \
      "$exe" "${dirs[@]}" "${limit[@]}" -max_len="$(max_len "$t")" -rss_limit_mb=2048 -timeout=10 \
      -print_final_stats=1 -artifact_prefix="$work/artifacts/$t-" > "$log" 2>&1; then
    result="0 crashes"
  else
    result="FAILED (log: $log)"
    status=1
    grep -E "ERROR|SUMMARY|Test unit written|==[0-9]+==" "$log" | head -20 >&2 || true
  fi
  end=$(date +%s.%N)
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  awk -v t="$t" -v n="${runs:-0}" -v s0="$start" -v s1="$end" -v r="$result" 'BEGIN {
    d = s1 - s0; printf "fuzz %s: %d executions in %.0f s (%.0f/s), %s\n", t, n, d, n / (d > 0 ? d : 1), r }'
done
exit $status
