#!/usr/bin/env bash
# Every benchmark, as README.md ("Benchmarks") shows them: the ops at 4096 x 4096 (and at 8192 x
# 8192 where the machine has the memory: about 26 GB available; on the 24 GB CI class the
# run was killed for memory at compose, see README), then the pipeline at 4096 (a
# 1M-vertex correspondence, a 1M-triangle bake, frames). Tables on stdout; one JSON line per row
# appended to the file named (default bench.jsonl), tagged with the commit, for tracking.
#   bash benchmarks/run.sh [OUT.jsonl] [BUILD_DIR]
set -euo pipefail
out=${1:-bench.jsonl}
build=${2:-build}
here=$(cd "$(dirname "$0")/.." && pwd)
for b in furrow_bench_ops furrow_bench_pipeline; do
  if [ ! -x "$build/benchmarks/$b" ]; then
    echo "benchmarks/run.sh: $build/benchmarks/$b is missing; build with FURROW_BENCHMARKS=1 bash tools/install.sh" >&2
    exit 2
  fi
done
commit=$(git -C "$here" rev-parse --short HEAD 2>/dev/null || echo unknown)
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
"$build/benchmarks/furrow_bench_ops" --size 4096 --repeats 3 --json "$tmp"
free_kb=$(awk '/MemAvailable/ {print $2}' /proc/meminfo)
if [ "$free_kb" -gt $((26 * 1024 * 1024)) ]; then
  "$build/benchmarks/furrow_bench_ops" --size 8192 --repeats 1 --skip-extract --json "$tmp"
else
  echo "benchmarks/run.sh: 8192 x 8192 skipped: $((free_kb / 1024)) MB available, about 26 GB needed"
fi
"$build/benchmarks/furrow_bench_pipeline" --size 4096 --frames 4 --json "$tmp"
sed "s/^{/{\"commit\":\"$commit\",/" "$tmp" >>"$out"
echo "benchmarks/run.sh: $(wc -l <"$tmp") rows appended to $out"
