#!/usr/bin/env bash
# ctest cli.batch: furrow batch and furrow run on Jerry the Ogre at 128 texels
# (docs/jobs.md "Batches", "Resuming", "The setup cache"): takes with the same examples and target share one
# setup (the log says so), a second process finds it in the cache; chunks cover every frame once;
# killed with SIGKILL and rerun, no frame is lost, none is corrupt and none that was complete is
# made again (its files keep their inode and time), and the result is the bytes of a clean run;
# SIGTERM exits 6 with whole frames only; --status exits 7 while chunks are incomplete; a
# damaged frame is made again; a damaged binding in the cache is bound again; negative frame numbers get their own names; bad manifests are
# refused naming the take. Skipped (passing) where ../shared/data is absent.
set -euo pipefail
furrow=$1 data=$2 out=$3 src=$4
if [ ! -f "$data/jerry/bs_rest.obj" ]; then echo "skipped: $data is not here"; exit 0; fi
rm -rf "$out" && mkdir -p "$out" && cd "$out"
job=$src/examples/jerry.json
fail() { echo "FAIL: $*"; exit 1; }
expect() {  # expect CODE TEXT command...
  local code=$1 text=$2; shift 2
  set +e; "$@" > /dev/null 2> err.txt; local rc=$?; set -e
  if [ "$rc" != "$code" ] || ! grep -qF -- "$text" err.txt; then
    echo "expected exit $code and \"$text\" from: $*"; echo "got exit $rc:"; cat err.txt; exit 1
  fi
}
count() { find "$1" -maxdepth 1 -name "$2" 2> /dev/null | wc -l; }  # 0 before the folder exists
hashes() { (cd "$1" && sha256sum ./*/frames/normal.*.exr ./*/frames/normal_ts.*.exr ./*/frames/mesh.*.obj ./*/frames/weights.csv); }

# Three takes: a and b share examples and target (one setup), c has other sigmas (another).
cat > takes.json <<JSON
{
  "cache": {"folder": "cache"},
  "chunks": 4,
  "defaults": {"maps": {"size": 128, "sigmas": [1, 3, 9]}, "output": {"previews": false}},
  "takes": [
    {"name": "a", "job": "$job", "frames": "1-6", "output": {"folder": "out/a"}},
    {"name": "b", "job": "$job", "frames": "7-18", "output": {"folder": "out/b"}},
    {"name": "c", "job": "$job", "frames": "1-4", "maps": {"sigmas": [2, 4, 8]},
     "output": {"folder": "out/c"}}
  ]
}
JSON
start=$(date +%s.%N)
"$furrow" batch takes.json > first.out 2> first.err
cold=$(echo "$(date +%s.%N) - $start" | bc)
# stdout: each take's frames folder (docs/cli.md "stdout and stderr": stdout is the result).
for t in a b c; do grep -q "out/$t/frames$" first.out || fail "stdout lacks take $t's frames: $(cat first.out)"; done
grep -q "take b: the setup of take a shared" first.err || fail "takes a and b did not share a setup: $(cat first.err)"
[ "$(grep -c 'baked and extracted' first.err)" = 2 ] || fail "expected two setups made (a, c)"
for t in a:6 b:12 c:4; do
  n=${t#*:} t=${t%:*}
  [ "$(count out/$t/frames 'normal.*.exr')" = "$n" ] || fail "take $t: $(count out/$t/frames 'normal.*.exr') frames, expected $n"
  [ "$(count out/$t/frames 'frame.*.json')" = "$n" ] || fail "take $t: records missing"
  [ "$(wc -l < out/$t/frames/weights.csv)" = $((n + 1)) ] || fail "take $t: weights.csv rows"
done
"$furrow" batch takes.json --status --chunks 4 > status.txt
grep -q "incomplete chunks: none" status.txt || fail "status: $(cat status.txt)"
# A rerun makes nothing; a new process finds both setups in the cache.
"$furrow" batch takes.json 2> again.err
grep -q "batch done in .*: 0 frame(s) made.*22 kept" again.err || fail "rerun: $(tail -3 again.err)"
[ "$(grep -c 'from the setup cache' again.err)" -ge 2 ] || fail "rerun did not use the cache"
grep -q "baked and extracted" again.err && fail "rerun baked again"
hashes out > clean.sha
mv out clean
# The target's bindings are in the cache; a damaged one is bound again (the chunks below read
# them, and must make the clean bytes).
ls cache/bindings-*/binding-*.bin > /dev/null || fail "no binding of the target in the cache"
for f in cache/bindings-*/binding-*.bin; do head -c 1000 "$f" > "$f.cut" && mv "$f.cut" "$f"; done

# Chunks: 1 and 3 alone (3 from a Slurm array's index), then the status names 0 and 2.
"$furrow" batch takes.json --chunk 1 --chunks 4 2> chunk1.err
SLURM_ARRAY_TASK_ID=3 SLURM_ARRAY_TASK_COUNT=1 SLURM_ARRAY_TASK_MIN=3 "$furrow" batch takes.json 2> chunk3.err
grep -q "chunk 3 of 4: 6 frame(s) of 2 take(s)" chunk3.err || fail "chunk 3: $(head -3 chunk3.err)"
set +e; "$furrow" batch takes.json --status > status.txt; rc=$?; set -e
[ $rc = 7 ] || fail "--status exits $rc with chunks missing, expected 7"
grep -q "incomplete chunks: 0,2" status.txt || fail "status: $(cat status.txt)"
"$furrow" batch takes.json --chunk 0 2> /dev/null
"$furrow" batch takes.json --chunk 2 2> /dev/null
"$furrow" batch takes.json --status > /dev/null || fail "chunks 0-3 do not complete the batch"
hashes out | diff - clean.sha > /dev/null || fail "chunks made other bytes than one process"
rm -rf out

# --jobs 2: the setups once, then the chunks in two processes.
"$furrow" batch takes.json --jobs 2 2> jobs.err
grep -q "all 4 chunk(s) done" jobs.err || fail "--jobs: $(tail -3 jobs.err)"
hashes out | diff - clean.sha > /dev/null || fail "--jobs 2 made other bytes"
rm -rf out

# SIGKILL mid-take, then a rerun: nothing lost, nothing complete made again, the clean bytes.
"$furrow" batch takes.json --frames-in-flight 1 2> killed.err &
pid=$!
for _ in $(seq 4000); do  # up to 200 s (a sanitizer build is slow)
  [ "$(count out/b/frames 'frame.*.json')" -ge 3 ] && break
  sleep 0.05
done
kill -9 $pid; wait $pid 2> /dev/null || true
kept=$(cd out && ls ./*/frames/frame.*.json | wc -l)
[ "$kept" -ge 9 ] || fail "the kill came too early: $kept records"
(cd out && for f in ./*/frames/normal.*.exr; do stat -c '%n %i %Y' "$f"; done) > before.txt
"$furrow" batch takes.json 2> resumed.err
grep -q "complete from an earlier run, kept" resumed.err || fail "resume: $(cat resumed.err)"
made=$(grep -o "batch done in .*: [0-9]* frame(s) made" resumed.err | grep -o "[0-9]* frame" | grep -o "[0-9]*")
[ "$made" = $((22 - kept)) ] || fail "resume made $made frames, expected $((22 - kept)) ($kept were complete)"
(cd out && for f in ./*/frames/normal.*.exr; do stat -c '%n %i %Y' "$f"; done) > after.txt
while read -r line; do grep -qxF "$line" after.txt || fail "a complete frame was written again: $line"; done < <(head -n "$kept" before.txt)
hashes out | diff - clean.sha > /dev/null || fail "resumed take differs from a clean run"
[ -z "$(find out -name '*.furrow-tmp.*')" ] || fail "temporaries of the killed run are left: $(find out -name '*.furrow-tmp.*')"

# A damaged frame is made again; --overwrite makes every frame again.
printf 'x' | dd of=out/b/frames/normal.0009.exr bs=1 seek=100 conv=notrunc 2> /dev/null
"$furrow" batch takes.json 2> damaged.err
grep -q "frame 9 made again: normal.0009.exr does not have its recorded SHA-256" damaged.err || fail "damaged: $(cat damaged.err)"
hashes out | diff - clean.sha > /dev/null || fail "the damaged frame was not made whole"
"$furrow" batch takes.json --overwrite 2> overwrite.err
grep -q ": 22 frame(s) made" overwrite.err || fail "--overwrite: $(tail -2 overwrite.err)"

# SIGTERM: exit 6, every frame on disk whole and recorded.
rm -rf out
"$furrow" batch takes.json --frames-in-flight 1 2> term.err &
pid=$!
for _ in $(seq 4000); do  # up to 200 s (a sanitizer build is slow)
  [ "$(count out/a/frames 'frame.*.json')" -ge 2 ] && break
  sleep 0.05
done
kill -TERM $pid
set +e; wait $pid; rc=$?; set -e
[ $rc = 6 ] || fail "SIGTERM: exit $rc, expected 6 (cancelled): $(tail -3 term.err)"
for f in out/*/frames/normal.*.exr; do
  r=${f/normal./frame.}; [ -f "${r%.exr}.json" ] || fail "$f has no record after SIGTERM"
done

# Two signals at once (GNU timeout sends one to the command and one to its group), while the
# setup builds its kernels: still exit 6, not killed by the second (tools/furrow/stop_signals.hpp).
rm -rf out
"$furrow" batch takes.json --frames-in-flight 1 2> int2.err &
pid=$!
for _ in $(seq 4000); do
  grep -q . int2.err && break
  sleep 0.01
done
kill -INT $pid
kill -INT $pid
set +e; wait $pid; rc=$?; set -e
[ $rc = 6 ] || fail "two SIGINTs at once: exit $rc, expected 6 (cancelled): $(tail -3 int2.err)"

# furrow run: --frames, then a rerun keeps them.
cp "$job" run_job.json
python3 - run_job.json "$src/examples" "$out/run" <<'PY'
import json, os, sys
path, base, folder = sys.argv[1:4]
j = json.load(open(path))
def fix(p): return p if os.path.isabs(p) else os.path.normpath(os.path.join(base, p))
j["examples"]["neutral"] = fix(j["examples"]["neutral"])
j["examples"]["landmarks"] = fix(j["examples"]["landmarks"])
j["examples"]["expressions"] = {k: fix(v) for k, v in j["examples"]["expressions"].items()}
j["target"]["mesh"] = fix(j["target"]["mesh"]); j["target"]["landmarks"] = fix(j["target"]["landmarks"])
j["sequence"]["keyframes"] = fix(j["sequence"]["keyframes"])
j["maps"] = {"size": 128, "sigmas": [1, 3, 9]}
j["output"] = {"folder": folder, "previews": False}
json.dump(j, open(path, "w"))
PY
"$furrow" run run_job.json --frames 2-4 --cache cache 2> run1.err
[ "$(count run/frames 'normal.*.exr')" = 3 ] || fail "run --frames 2-4: $(ls run/frames)"
grep -q "from the setup cache" run1.err || fail "furrow run did not use the batch's cache"
"$furrow" run run_job.json --frames 2-4 --cache cache 2> run2.err
grep -q "3 frame(s) in .*: 0 made, 3 kept" run2.err || fail "run rerun: $(tail -1 run2.err)"
# weights.csv is the whole take's (frames 1-24), gathered once all are made, never a part's.
[ ! -f run/frames/weights.csv ] || fail "weights.csv written from frames 2-4 of the take's 24"
"$furrow" run run_job.json --frames 1,5-24 --cache cache 2> run3.err
[ "$(wc -l < run/frames/weights.csv)" = 25 ] || fail "weights.csv after every frame: $(wc -l < run/frames/weights.csv) lines, expected 25"

# Negative frames have their own names.
cat > negative.json <<'JSON'
{"keyframes": [{"frame": -3, "weights": {}}, {"frame": 1, "weights": {"smile": 1}}]}
JSON
cat > negative_takes.json <<JSON
{"cache": {"folder": "cache"},
 "takes": [{"name": "n", "job": "$out/run_job.json", "sequence": {"keyframes": "negative.json"},
            "output": {"folder": "neg"}}]}
JSON
"$furrow" batch negative_takes.json 2> neg.err
for f in -0003 -0002 -0001 0000 0001; do
  [ -f "neg/frames/normal.$f.exr" ] || fail "no neg/frames/normal.$f.exr: $(ls neg/frames)"
done

# Bad manifests: exit 3 naming the manifest, the take and the key.
sed 's|"name": "b"|"name": "../b"|' takes.json > bad_name.json
expect 3 "takes[1].name is '../b'" "$furrow" batch bad_name.json
sed 's|"out/b"|"out/a"|' takes.json > same_folder.json
expect 3 "takes 'a' and 'b' both write" "$furrow" batch same_folder.json
sed 's|"frames": "7-18"|"frame": "7-18"|' takes.json > bad_key.json
expect 3 "take b': \"frame\" is not a known key" "$furrow" batch bad_key.json
sed 's|"chunks": 4|"chunks": 0|' takes.json > bad_chunks.json
expect 3 "chunks is 0, expected a whole number" "$furrow" batch bad_chunks.json
expect 2 "chunk 4 of 4: expected 0 to 3" "$furrow" batch takes.json --chunk 4
expect 2 "SLURM_ARRAY_TASK_ID is 'x'" env SLURM_ARRAY_TASK_ID=x "$furrow" batch takes.json

# A take whose frames cannot be had fails alone: the others are made, the exit code is its 3.
sed 's|"frames": "1-4"|"frames": "900"|' takes.json > bad_frames.json
rm -rf out/c
expect 3 "take c failed (exit code 3)" "$furrow" batch bad_frames.json
grep -qF "1 take(s) failed: c" err.txt || fail "bad frames: $(tail -3 err.txt)"
[ "$(count out/a/frames 'normal.*.exr')" = 6 ] || fail "take a was not made beside the failed c"
# --status counts every take it can read and says the one it cannot (exit 3, its error).
set +e; "$furrow" batch bad_frames.json --status > status_bad.txt 2> status_bad.err; rc=$?; set -e
[ "$rc" = 3 ] || fail "--status with a bad take: exit $rc"
grep -q "^take a: 6 of 6 frame(s) complete" status_bad.txt && grep -q "^take c: cannot be read: .*frame 900" status_bad.txt \
  && grep -q "frame(s) complete$" status_bad.txt || fail "--status with a bad take: $(cat status_bad.txt)"

# A cache folder that does not exist is said to be none (a mistyped path is not taken silently).
"$furrow" cache --cache no_such_cache > /dev/null 2> nocache.err
grep -q "no_such_cache does not exist (yet): an empty cache" nocache.err || fail "cache: $(cat nocache.err)"
# furrow cache lists the artifacts and prunes them to a size.
"$furrow" cache --cache cache > cache.txt
grep -q "^6 artifact(s)" cache.txt || fail "cache: $(cat cache.txt)"
"$furrow" cache --cache cache --prune --max-gb 0 > pruned.txt 2> prune.err
grep -q "^0 artifact(s)" pruned.txt || fail "prune: $(cat pruned.txt)"
echo "cold batch of 22 frames in 3 takes: ${cold} s"
echo "cli batch: ok"
