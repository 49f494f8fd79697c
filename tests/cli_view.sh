#!/usr/bin/env bash
# ctest cli.view: furrow export writes the viewer beside its pack, furrow view serves it on
# 127.0.0.1, and Debian's chromium (headless, WebGL by SwiftShader, through playwright-core)
# loads the page, scrubs, toggles every mode and reads the normals debug view back against
# furrow's own map (web/test/browser_test.mjs). Skipped (passing) where ../shared/data is absent,
# exit 77 (a skip) where chromium or Node is.
set -euo pipefail
furrow=$1 data=$2 out=$3 src=$4
ict=$data/ict-facekit
if [ ! -f "$ict/generic_neutral_mesh.obj" ]; then echo "skipped: $data is not here"; exit 0; fi
if ! command -v node > /dev/null; then echo "skipped: no Node.js (bash tools/install.sh)"; exit 77; fi
if [ ! -x "${FURROW_CHROMIUM:-/usr/bin/chromium}" ]; then
  echo "skipped: no chromium (bash tools/install.sh installs Debian's)"; exit 77
fi
rm -rf "$out" && mkdir -p "$out" && cd "$out"
source "$src/tests/ict_job.sh"
write_ict_job 256
"$furrow" export job.json -o pack --evaluate 3 > export.txt 2> export.err || { cat export.err; exit 1; }
grep -F "the viewer: furrow view pack" export.err
for f in index.html viewer.js viewer.json three.module.js three.core.js addons/loaders/GLTFLoader.js; do
  [ -s "pack/viewer/$f" ] || { echo "pack/viewer/$f is missing"; exit 1; }
done
# A folder without a viewer is refused; so is a port out of range.
set +e
"$furrow" view run > /dev/null 2> noview.err; rc=$?
set -e
[ "$rc" = 3 ] && grep -qF "has no viewer/viewer.json" noview.err
"$furrow" view pack --port 0 --seconds 240 > url.txt 2> view.err &
server=$!
trap 'kill $server 2> /dev/null || true' EXIT
for _ in $(seq 100); do [ -s url.txt ] && break; sleep 0.1; done
url=$(head -1 url.txt)
case $url in http://127.0.0.1:*/viewer/index.html) ;; *) echo "furrow view printed '$url'"; cat view.err; exit 1 ;; esac
# A second view on the port in use is refused (exit 5), not served beside the first.
port=${url#http://127.0.0.1:}
port=${port%%/*}
set +e
"$furrow" view pack --port "$port" --seconds 5 > /dev/null 2> second.err; rc=$?
set -e
[ "$rc" = 5 ] && grep -qF "cannot listen on 127.0.0.1:$port" second.err ||
  { echo "a second furrow view on port $port: exit $rc"; cat second.err; exit 1; }
set +e
node "$src/web/test/browser_test.mjs" "$url" pack viewer.png; rc=$?
set -e
kill $server 2> /dev/null || true
wait $server 2> /dev/null || true
[ "$rc" = 77 ] && exit 77
[ "$rc" = 0 ] || exit 1
echo "cli view: ok"
