#!/usr/bin/env bash
# ctest cli.demo: furrow demo at a small size completes, writes its report, and furrow beats
# both baselines (large scale only, raw details) in every expression's wrinkle region, for the
# coarse and the dense example set, and does not leak the example's aging lines as the raw
# details do; writes its engine pack and viewer (furrow export, furrow view); on the dense set (a scan's meshes) the default path also beats the same path
# without the large-scale split (docs/method.md 4.1). Needs nothing downloaded.
set -euo pipefail
furrow=$1 out=$2
rm -rf "$out"
"$furrow" demo -o "$out" --size 256 --frames 1-2
test -s "$out/report.md" && test -s "$out/comparison.png" && test -s "$out/frames/normal.0002.exr"
test -s "$out/faces/target_neutral.obj" && test -s "$out/faces/example_smile.normal.exr"
test -s "$out/faces/dense_example_smile.obj"
# The engine pack of the target person and its viewer beside the report (furrow view).
test -s "$out/export/pack.json" && test -s "$out/export/target.glb" && test -s "$out/export/weights.csv"
test -s "$out/export/viewer/viewer.json" && test -s "$out/export/viewer/index.html"
python3 - "$out/results.jsonl" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
by = {(r["examples"], r["expression"], r["method"]): r for r in rows}
assert {r["examples"] for r in rows} == {"coarse", "dense"}, "both example sets"
for s in ("coarse", "dense"):
    for e in sorted({r["expression"] for r in rows}):
        f, l, raw = by[(s, e, "furrow")], by[(s, e, "large scale only")], by[(s, e, "raw details")]
        print(f"{s} {e}: wrinkles furrow {f['wrinkles_mean']:.2f}, large scale {l['wrinkles_mean']:.2f}, raw {raw['wrinkles_mean']:.2f};"
              f" leak furrow {f['leak_mean']:.2f}, raw {raw['leak_mean']:.2f}")
        assert f["wrinkles_mean"] < l["wrinkles_mean"], (s, e)
        assert f["wrinkles_mean"] < raw["wrinkles_mean"], (s, e)
        assert f["leak_mean"] < 0.6 * raw["leak_mean"], (s, e)
        if s == "dense":
            u = by[(s, e, "without the split")]
            print(f"  without the split {u['wrinkles_mean']:.2f}")
            assert f["wrinkles_mean"] < 0.5 * u["wrinkles_mean"], e
PY
echo "cli demo: ok"
