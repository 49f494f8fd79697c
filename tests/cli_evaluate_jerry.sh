#!/usr/bin/env bash
# ctest cli.evaluate_jerry: the real-face evaluation runs; furrow (the examples split into large
# scale and details, docs/method.md 4.1) beats the raw details in every expression's wrinkle
# region, and the large scale alone and furrow without the split in smile and ears. Blink is
# the known exception (issue 15, README "Proof that it works"): there the split is worse than
# without it and than the large scale alone; it is held from getting worse still. Skipped
# (passing) where ../shared/data is absent.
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
    assert ours < raw, e
    if e == "blink":
        assert ours < 1.3 * unsplit and ours < 1.25 * large, e
    else:
        assert ours < large and ours < unsplit, e
PY
test -s "$out/report.md"
echo "cli evaluate-jerry: ok"
