#!/usr/bin/env bash
# ctest cli.contract: the command-line contract of docs/cli.md, over every command's --help and
# a few behaviours of each kind (arguments, renamed options, errors, stdout, --json).
set -uo pipefail
furrow=$1 out=$2
rm -rf "$out" && mkdir -p "$out" && cd "$out" || exit 1
failures=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}

# --- every command's --help -------------------------------------------------------------------
commands=$("$furrow" --help | sed -n '/^commands:/,/^$/p' | awk 'NF && $1 != "commands:" {print $1}')
[ "$(echo "$commands" | wc -w)" -ge 19 ] || fail "furrow --help lists $(echo "$commands" | wc -w) commands"
# The checks below pipe the help into grep -q, which may stop reading at its match: under
# pipefail the writer's SIGPIPE would fail a check that matched (seen under load in CI).
set +o pipefail
for c in $commands; do
  help=$("$furrow" "$c" --help 2>&1) || fail "$c --help exits $?"
  echo "$help" > "help_$c.txt"
  first=$(head -n 1 <<< "$help")
  [[ "$first" == "usage: furrow $c"* ]] || fail "$c: help does not start with its usage: '$first'"
  echo "$help" | grep -q '^example:' || fail "$c: help has no example"
  # Defaults as written: no 0.80000000000000004.
  if echo "$help" | grep -Eq '\(=-?[0-9]*\.[0-9]{7,}'; then
    fail "$c: a default printed with every digit: $(echo "$help" | grep -Eo '\(=-?[0-9]*\.[0-9]{7,}[^)]*\)' | head -1)"
  fi
  # Arguments are shown as arguments, never as options.
  for a in $(echo "$help" | sed -n '/^arguments:/,/^$/p' | awk 'NF && $1 != "arguments:" {print $1}'); do
    opt=--$(echo "$a" | tr 'A-Z_' 'a-z-')
    echo "$help" | sed '/^arguments:/,/^$/d' | grep -q -- "$opt \| $opt\]" &&
      fail "$c: argument $a is also listed as the option $opt"
  done
  # One spelling per concept.
  for old in --out --like --neutral-like --target-like --tangent --correspondence-a; do
    echo "$help" | grep -Eq -- "(^| )$old( |$)" && fail "$c: has $old (docs/cli.md: one spelling per concept)"
  done
  echo "$help" | grep -q -- '-t \[ --template \]' && fail "$c: -t is --target, not --template"
  if echo "$help" | grep -q -- '--target \]\|--target arg'; then
    echo "$help" | grep -q -- '-t \[ --target \]' || fail "$c: --target without -t"
  fi
  if echo "$help" | grep -q -- '--output'; then
    echo "$help" | grep -q -- '-o \[ --output \]' || fail "$c: --output without -o"
  fi
  if echo "$help" | grep -q -- '--storage'; then
    echo "$help" | grep -A1 -- '--storage' | grep -q numerics || fail "$c: --storage is not the device numerics"
  fi
  if echo "$help" | grep -q -- '--frames arg'; then
    echo "$help" | grep -A2 -- '--frames arg' | grep -Eq '[0-9]+-[0-9]+' || fail "$c: --frames is not a range"
  fi
  if echo "$help" | grep -Eq -- '--size arg \(=[0-9]+\)'; then
    size=$(echo "$help" | grep -Eo -- '--size arg \(=[0-9]+\)' | grep -Eo '[0-9]+')
    [ "$c" = tune ] || [ "$size" = 1024 ] || fail "$c: --size defaults to $size, not 1024 (docs/cli.md: Map size)"
  fi
done
set -o pipefail
# Every device command has --json and --summary.
for c in extract transfer animate run demo evaluate-jerry tune info devices; do
  grep -q -- '--json' "help_$c.txt" || fail "$c: no --json"
done

# --- errors: one line, one prefix, the documented code ------------------------------------------
check_error() {  # expected-code pattern command...
  local code=$1 pattern=$2
  shift 2
  "$furrow" "$@" > stdout.txt 2> stderr.txt
  local rc=$?
  [ "$rc" = "$code" ] || fail "furrow $*: exit $rc, expected $code ($(cat stderr.txt))"
  grep -q -- "$pattern" stderr.txt || fail "furrow $*: stderr '$(cat stderr.txt)' lacks '$pattern'"
  [ "$(wc -l < stderr.txt)" = 1 ] || fail "furrow $*: the error is $(wc -l < stderr.txt) lines"
  [ "$(grep -o "furrow $1: " stderr.txt | wc -l)" = 1 ] || fail "furrow $*: the prefix is not once: $(cat stderr.txt)"
  [ -s stdout.txt ] && fail "furrow $*: an error printed on stdout: $(cat stdout.txt)"
  return 0
}
check_error 2 "missing argument MESH" bake
check_error 2 "missing argument JOB" run
check_error 2 "missing argument FILE" info
check_error 2 "MESH is an argument, not an option" bake --mesh x.obj -o maps
check_error 2 "use -o/--output" demo --out somewhere
check_error 2 "use -o/--output" extract --neutral-map a.exr -m s=b.exr --out x
check_error 2 "use --neutral-map" extract --neutral a.exr
check_error 2 "use -m/--expression-map" extract --neutral-map a.exr -e s=b.exr
check_error 2 "use --correspondence" bake face.obj --like c.json -o maps
check_error 2 "use --template" correspond face.obj -t t.json -o x
check_error 2 "use --neutral-correspondence" transfer --neutral-like c.json
check_error 2 "use --file-precision" normals d.png --storage half -o n.exr
check_error 2 "too many arguments" normals d.png n.exr
# An expression weighed twice is refused, not the last of the two taken silently.
t_args="--neutral n.obj --neutral-correspondence c.json -t t.obj --target-correspondence tc.json -D a=x.exr -e a=e.obj"
check_error 2 "names 'a' twice" transfer $t_args -w a=1 -w a=2 -o o
check_error 2 "names 'a' in region 'mouth' twice" transfer $t_args -w a=1 --region-weight mouth:a=1 --region-weight mouth:a=2 -o o
# A device not found names the devices there, on the error's one line.
check_error 2 "device index 7 is out of range; expected 0.." devices -d 7
check_error 2 "a name among: 0: " devices -d no-such-device
check_error 2 "unknown option --outp" synth --outp x
check_error 2 "--frames is a range now" demo --frames 8
# A bad --frames is refused as the options are read, before the job (which need not exist here).
for c in run export; do
  check_error 2 '--frames: frame range "5-1"' $c /nonexistent/job.json --frames 5-1
  check_error 2 "--frames is empty" $c /nonexistent/job.json --frames " "
done
check_error 2 '--format: pack format "tiff"' export /nonexistent/job.json --format tiff
# A number an option takes is finite: NaN and infinities are usage errors, not silent results.
check_error 2 "strength nan: expected a finite number" normals d.png --strength nan -o n.exr
check_error 2 "threshold inf: expected a finite number" extract --neutral-map a.exr -m s=b.exr --threshold inf -o x
check_error 2 "is not a comma-separated list of finite numbers" extract --neutral-map a.exr -m s=b.exr --sigmas 2,1e39 -o x
check_error 3 "cannot open the job file" run /nonexistent/job.json
check_error 3 "nothing.png" info nothing.png
check_error 3 "cannot open the job file '.': it is not a regular file" run .
# Found by a new user: values out of range refused before any work, a mistyped folder not a skip.
check_error 2 "--unit-mm -10: expected > 0" landmarks f.obj -r r.obj --reference-landmarks l.json -o x.json --unit-mm -10
check_error 2 "--unit-mm 0: expected > 0" correspond-error --mesh-a a.obj --atlas-a b.obj --mesh-b c.obj --atlas-uvs-b --unit-mm 0
check_error 2 "--max-degrees -1: expected 0" preview d.exr -o p.png --max-degrees -1
check_error 3 "--data 'no_such_folder' holds no rest mesh 'bs_rest.obj'" evaluate-jerry --data no_such_folder -o ej
check_error 2 "--sigmas is empty" evaluate-jerry --data no_such_folder --sigmas "" -o ej
check_error 2 "--max-gb goes with --prune" cache --cache notacache --max-gb 5
# The cache's prune touches its own artifacts and locks alone: a folder given by mistake keeps
# its lock files and its folders, even one holding an artifact.json of its own.
mkdir -p notacache/my-notes && printf 'version = 3\n' > notacache/Cargo.lock && echo '{}' > notacache/my-notes/artifact.json
touch -d '2 hours ago' notacache/Cargo.lock
"$furrow" cache --cache notacache --prune --max-gb 0 > /dev/null 2>&1 || fail "cache --prune: exit $?"
test -f notacache/Cargo.lock && test -f notacache/my-notes/artifact.json || fail "cache --prune removed files not its own: $(ls -R notacache)"
# An output never replaces an input (furrow/input_files.hpp): a bumpy strip smoothed onto itself
# is refused (exit 5) and left as it was; the same bytes again would change nothing.
printf 'v 0 0 0\nv 1 0 0.3\nv 2 0 0\nv 3 0 0.3\nv 0 1 0.3\nv 1 1 0\nv 2 1 0.3\nv 3 1 0\nv 0 2 0\nv 1 2 0.3\nv 2 2 0\nv 3 2 0.3\n' > bumpy.obj
for r in 0 1; do for c in 1 2 3; do
  a=$((r * 4 + c)) b=$((r * 4 + c + 1)) d=$((r * 4 + c + 4)) e=$((r * 4 + c + 5))
  printf 'f %d %d %d\nf %d %d %d\n' $a $b $e $a $e $d >> bumpy.obj
done; done
cp bumpy.obj bumpy.orig.obj
check_error 5 "'bumpy.obj' is an input of this command" smooth bumpy.obj -o bumpy.obj
cmp -s bumpy.obj bumpy.orig.obj || fail "smooth -o its input changed the input"
ln -sf bumpy.obj link.obj
check_error 5 "is an input of this command" smooth bumpy.obj -o link.obj
cmp -s bumpy.obj bumpy.orig.obj || fail "smooth -o a link to its input changed the input"
# furrow kernels fills the program cache: one it cannot write is a failure (exit 5), not a
# success that leaves nothing.
touch not_a_folder
FURROW_CACHE_DIR=$PWD/not_a_folder check_error 5 "took 0 of the" kernels
# An output is written in the format its name says, or refused.
check_error 2 "expected a file name ending in .obj" smooth bumpy.obj -o bumpy.ply
check_error 2 "expected a file name ending in .exr" normals d.png -o n.png

# --- stdout is the result -------------------------------------------------------------------
# A 4x4 grey PNG, made here (no data needed).
base64 -d > height.png <<'EOF'
iVBORw0KGgoAAAANSUhEUgAAAAQAAAAECAAAAACMmsGiAAAAGElEQVR4nGNg0AioYBCxSekBMRYwABlbAC1kBaFmX7SKAAAAAElFTkSuQmCC
EOF
"$furrow" normals height.png -o n.exr > stdout.txt 2> stderr.txt || fail "normals: exit $? ($(cat stderr.txt))"
[ "$(cat stdout.txt)" = n.exr ] || fail "normals: stdout is '$(cat stdout.txt)', expected the path written"
"$furrow" smooth bumpy.obj -o smoothed.obj > stdout.txt 2> stderr.txt || fail "smooth: exit $? ($(cat stderr.txt))"
[ "$(cat stdout.txt)" = smoothed.obj ] || fail "smooth: stdout is '$(cat stdout.txt)', expected the path written"
# A file name as long as the file system allows (255 bytes) is written: its temporary is cut to fit.
long=$(printf 'n%.0s' {1..251}).exr
"$furrow" normals height.png -o "$long" > /dev/null 2>&1 || fail "normals -o a 255-byte name: exit $?"
test -s "$long" && rm "$long"
"$furrow" info n.exr > info.txt || fail "info: exit $?"
grep -q "4 x 4\|4x4" info.txt || fail "info: no size in '$(head -3 info.txt)'"
"$furrow" info n.exr height.png --json > info.json || fail "info --json: exit $?"
python3 - info.json <<'EOF' || fail "info --json: $(cat info.json | head -5)"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["schema_version"] == 1 and d["command"] == "info", d
assert [f["path"] for f in d["files"]] == ["n.exr", "height.png"], d["files"]
p = d["files"][0]["parts"][0]
assert p["width"] == 4 and p["height"] == 4, p
assert {c["name"] for c in p["channels"]} >= {"R", "G", "B"}, p["channels"]
EOF
"$furrow" devices --json > devices.json || fail "devices --json: exit $?"
python3 - devices.json <<'EOF' || fail "devices --json: $(head -5 devices.json)"
import json, sys
d = json.load(open(sys.argv[1]))
assert d["schema_version"] == 1 and d["devices"], d
assert sum(1 for x in d["devices"] if x["chosen"]) == 1, d["devices"]
assert d["devices"][d["chosen"]]["chosen"], d
EOF
# A device command's --json: its outputs and the run's summary.
"$furrow" normals height.png -o m.exr --file-precision float > /dev/null || fail "normals --file-precision: exit $?"
"$furrow" extract --neutral-map n.exr -m same=m.exr -o . --json > extract.json 2> extract.log ||
  fail "extract --json: exit $? ($(cat extract.log))"
python3 - extract.json <<'EOF' || fail "extract --json: $(head -20 extract.json)"
import json, os, sys
d = json.load(open(sys.argv[1]))
assert d["schema_version"] == 1 and d["command"] == "extract", d
assert d["outputs"] == ["./detail_same.exr"] and os.path.exists(d["outputs"][0]), d["outputs"]
s = d["summary"]
assert s["tasks"] > 0 and s["tasks_failed"] == 0 and len(s["devices"]) == 1, s
assert s["numerics"]["storage"] in ("float", "half") and s["schedule"]["tile_size"] > 0, s
EOF
"$furrow" extract --neutral-map n.exr -m same=m.exr -o . > extract.txt 2> /dev/null || fail "extract: exit $?"
[ "$(cat extract.txt)" = ./detail_same.exr ] || fail "extract: stdout is '$(cat extract.txt)'"
# The detail file's storage: half logs in rle by default; a lossy codec is refused before any work.
"$furrow" info --json detail_same.exr > detail_info.json || fail "info detail_same.exr: exit $?"
python3 - detail_info.json <<'EOF' || fail "extract: the detail file's channels and codec: $(head -c 600 detail_info.json)"
import json, sys
p = json.load(open(sys.argv[1]))["files"][0]["parts"][0]
names = {c["name"]: c for c in p["channels"]}
assert {"l1.x", "l1.y", "l1.z", "f1.x", "f1.w"} <= set(names) and "l1.w" not in names, names
assert all(c["type"] == "half" for c in p["channels"]), p["channels"]
assert p["compression"] == "rle", p
EOF
"$furrow" extract --neutral-map n.exr -m zipped=m.exr -o . --compression zip --zip-level 9 \
  --file-precision float > /dev/null 2>&1 || fail "extract --compression zip --zip-level 9: exit $?"
check_error 2 "compression dwaa with half channels would change the details" extract \
  --neutral-map n.exr -m same=m.exr -o . --compression dwaa
check_error 2 "compression pxr24 with float channels" extract \
  --neutral-map n.exr -m same=m.exr -o . --compression pxr24 --file-precision float
check_error 2 "zip-level 0: expected 1 to 9" extract --neutral-map n.exr -m same=m.exr -o . --zip-level 0

# --- input limits and device faults (docs/cli.md "Input limits", README "Faults") -------------
check_error 2 "limits 'pixels=5': expected NAME=VALUE" info n.exr --limits pixels=5
check_error 3 "width x height is 16, above the limit of 8 (raise it with --limits texels=N" \
  info height.png --limits texels=8
mkdir -p fault retry
FURROW_FAULTS=launch:0 check_error 2 "FURROW_FAULTS entry 'launch:0': expected alloc:N" \
  extract --neutral-map n.exr -m same=m.exr -o fault
# A kernel launch or a device allocation that fails in a run: exit 4, the error last on stderr,
# nothing left in the output folder.
for fault in launch:1 alloc:1 launch:3+; do
  rm -rf fault && mkdir fault
  FURROW_FAULTS=$fault "$furrow" extract --neutral-map n.exr -m same=m.exr -o fault \
    > stdout.txt 2> stderr.txt
  rc=$?
  [ "$rc" = 4 ] || fail "extract with $fault: exit $rc, expected 4 ($(cat stderr.txt))"
  tail -1 stderr.txt | grep -q "^furrow extract: error: .*failed with CL_.*: injected by FURROW_FAULTS$" ||
    fail "extract with $fault: stderr ends '$(tail -1 stderr.txt)'"
  [ -z "$(ls -A fault)" ] || fail "extract with $fault left $(ls -A fault)"
done
# A cached program binary the driver refuses (build:1, the cache warm from the runs above) is
# compiled again from source: the same detail file.
FURROW_FAULTS=build:1 "$furrow" extract --neutral-map n.exr -m same=m.exr -o retry \
  > /dev/null 2> retry.log || fail "extract with build:1: exit $? ($(cat retry.log))"
cmp -s retry/detail_same.exr detail_same.exr || fail "extract with build:1: other bytes"

if [ "$failures" -gt 0 ]; then
  echo "cli contract: $failures failure(s)"
  exit 1
fi
echo "cli contract: ok"
