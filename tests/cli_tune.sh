#!/usr/bin/env bash
# ctest cli.tune_and_profiles: furrow tune writes a profile for the device, furrow devices and
# every command's --summary see it, a user's option still wins over it, a bad profile file is an
# input error naming the file (exit 3), and tune refuses the options it searches (exit 2).
# Times are printed, never asserted.
set -euo pipefail
furrow=$1 out=$2
rm -rf "$out" && mkdir -p "$out"
export FURROW_PROFILES="$out/profiles.json"

expect_exit() {  # expect_exit CODE TEXT -- command...: the exit code and a line of its stderr
  local code=$1 text=$2
  shift 3
  set +e
  "$@" >"$out/stdout" 2>"$out/stderr"
  local rc=$?
  set -e
  if [ "$rc" != "$code" ] || ! grep -q -- "$text" "$out/stderr"; then
    echo "expected exit $code and '$text' from: $*; got $rc:" && cat "$out/stderr" && exit 1
  fi
}

"$furrow" devices | tee "$out/devices0.txt"
grep -q "tuning profile: none" "$out/devices0.txt"

"$furrow" tune --size 128 --repeats 1 2>&1 | tee "$out/tune.txt"
grep -q "search space: tile size" "$out/tune.txt"
grep -q "speed-up:" "$out/tune.txt"
grep -qx "$FURROW_PROFILES" "$out/tune.txt"
python3 - "$FURROW_PROFILES" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
assert p["furrow_profiles"] == 1 and len(p["profiles"]) == 1, p
e = p["profiles"][0]
assert e["schedule"]["texels_per_item"] in (1, 2, 4, 8, 16), e
assert "numerics" not in e, e  # numerics only when asked
assert e["tuned"]["map_size"] == 128 and e["tuned"]["tuned_ms"] > 0, e
PY
"$furrow" devices | tee "$out/devices1.txt"
grep -q "tuning profile: exact" "$out/devices1.txt"

# Every command loads it (--summary says so); an option given wins over it.
"$furrow" synth -o "$out/faces" --size 64 >/dev/null
"$furrow" extract --neutral-map "$out/faces/example_neutral.normal.exr" \
  -m smile="$out/faces/example_smile.normal.exr" -o "$out" --summary 2>"$out/extract.txt" >/dev/null
grep -q "tuning profile: exact ($FURROW_PROFILES)" "$out/extract.txt"
"$furrow" extract --neutral-map "$out/faces/example_neutral.normal.exr" \
  -m smile="$out/faces/example_smile.normal.exr" -o "$out" --summary --tile-size 48 \
  2>"$out/extract2.txt" >/dev/null
grep -q "tile 48," "$out/extract2.txt"

# A profile with numerics announces them when it sets them.
python3 - "$FURROW_PROFILES" <<'PY'
import json, sys
p = json.load(open(sys.argv[1]))
p["profiles"][0]["numerics"] = {"storage": "half", "blur": "auto"}
json.dump(p, open(sys.argv[1], "w"))
PY
"$furrow" extract --neutral-map "$out/faces/example_neutral.normal.exr" \
  -m smile="$out/faces/example_smile.normal.exr" -o "$out" 2>"$out/extract3.txt" >/dev/null
grep -q "numerics from the tuning profile" "$out/extract3.txt"

# Errors.
echo '{"furrow_profiles": 1, "profiles": [{"platform": 1}]}' >"$FURROW_PROFILES"
expect_exit 3 "profiles.json" -- "$furrow" devices
expect_exit 3 "profiles.json" -- "$furrow" extract --neutral-map "$out/faces/example_neutral.normal.exr" \
  -m smile="$out/faces/example_smile.normal.exr" -o "$out"
# tune reads the profile file it adds to before measuring: a bad one is said at once, and it
# measured nothing (no "search space" line).
expect_exit 3 "profiles.json" -- "$furrow" tune --size 128
if grep -q "search space" "$out/stderr"; then echo "tune measured before reading its profile file" && exit 1; fi
expect_exit 2 "give none of them" -- "$furrow" tune --size 128 --tile-size 512
FURROW_PROFILES=off expect_exit 2 "FURROW_PROFILES is off" -- "$furrow" tune --size 128
echo "cli tune: ok"
