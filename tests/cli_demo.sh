#!/usr/bin/env bash
# ctest cli.demo: furrow demo at a small size completes, writes its report, and furrow beats
# both baselines (large scale only, raw details) in every expression's wrinkle region and
# does not leak the example's aging lines as the raw details do. Needs nothing downloaded.
set -euo pipefail
furrow=$1 out=$2
rm -rf "$out"
"$furrow" demo -o "$out" --size 256 --frames 1-2
test -s "$out/report.md" && test -s "$out/comparison.png" && test -s "$out/frames/normal.0002.exr"
test -s "$out/faces/target_neutral.obj" && test -s "$out/faces/example_smile.normal.exr"
python3 - "$out/results.jsonl" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
by = {(r["expression"], r["method"]): r for r in rows}
for e in sorted({r["expression"] for r in rows}):
    f, l, raw = by[(e, "furrow")], by[(e, "large scale only")], by[(e, "raw details")]
    print(f"{e}: wrinkles furrow {f['wrinkles_mean']:.2f}, large scale {l['wrinkles_mean']:.2f}, raw {raw['wrinkles_mean']:.2f};"
          f" leak furrow {f['leak_mean']:.2f}, raw {raw['leak_mean']:.2f}")
    assert f["wrinkles_mean"] < l["wrinkles_mean"], e
    assert f["wrinkles_mean"] < raw["wrinkles_mean"], e
    assert f["leak_mean"] < 0.6 * raw["leak_mean"], e
PY
echo "cli demo: ok"
