#!/usr/bin/env bash
# ctest cli.evaluate_jerry: the real-face evaluation runs; furrow (the examples split into large
# scale and details, docs/method.md 4.1) beats both baselines (the capture alone, the raw
# details) in every expression's wrinkle region, and furrow 0.1's path without the split in
# smile and ears. On the blink (its lids masked since face68's lid bands are whole) furrow
# improves on the capture alone by a fifth (9.42 against 11.98 degrees) and the path without
# the split does better still (7.53): held there, at most 0.85 of the capture alone.
# Skipped (passing) where ../shared/data is absent.
set -euo pipefail
furrow=$1 data=$2 out=$3 src=$4
if [ ! -f "$data/jerry/bs_rest.obj" ]; then echo "skipped: $data is not here"; exit 0; fi
"$furrow" evaluate-jerry --data "$data/jerry" --landmarks "$src/examples/jerry.landmarks.json" \
  -o "$out" --size 1024 2>&1 | tee "$out.txt"
python3 - "$out.txt" <<'PY'
import sys
rows = {}
for line in open(sys.argv[1]):
    f = line.split()
    if len(f) >= 6 and f[0] in ("smile", "blink", "ears"):
        method = " ".join(f[1:-4])
        rows[(f[0], method)] = float(f[-2])  # wrinkle region mean
for e in ("smile", "blink", "ears"):
    ours, large, raw = rows[(e, "furrow")], rows[(e, "large scale only")], rows[(e, "raw details")]
    unsplit = rows[(e, "without the split")]
    print(f"{e}: wrinkle region furrow {ours:.2f}, large scale {large:.2f}, raw {raw:.2f}, without the split {unsplit:.2f}")
    assert ours < raw and ours < large, e
    if e == "blink":
        assert ours < 0.85 * large, e
    else:
        assert ours < unsplit, e
PY
test -s "$out/report.md"
echo "cli evaluate-jerry: ok"
