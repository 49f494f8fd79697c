#!/usr/bin/env bash
# One-command setup on Debian 12: installs furrow's dependencies from Debian's packages (only
# those missing, so a rerun is quick and needs no network) and builds into ./build.
#
#   bash tools/install.sh            # Release build with tests
#   BUILD_DIR=build-asan CMAKE_ARGS="-DFURROW_SANITIZE=address,undefined -DCMAKE_BUILD_TYPE=Debug" \
#     bash tools/install.sh          # a sanitizer build
#   FURROW_BENCHMARKS=1 bash tools/install.sh   # also the benchmarks (adds OpenCV)
#   FURROW_SLURM=0 bash tools/install.sh        # without Slurm (its test is then skipped)
#   FURROW_WEB=0 bash tools/install.sh          # without Node.js and web/'s npm packages
#   BUILD_DIR=build-clang CMAKE_ARGS="-DCMAKE_CXX_COMPILER=clang++" bash tools/install.sh
#                                    # a clang build (adds clang; CXX=clang++ works too)
#   BUILD_DIR=build-clang CMAKE_ARGS="-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#     -DFURROW_SANITIZE=address,undefined -DFURROW_FUZZ=ON -DFURROW_LINE_TABLES=ON" bash tools/install.sh
#                                    # CI's clang build: sanitizers and the fuzz targets
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config
  ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers pocl-opencl-icd clinfo
  libopenexr-dev libpng-dev libjpeg-dev nlohmann-json3-dev
  libcgal-dev libgmp-dev libmpfr-dev libeigen3-dev libsuitesparse-dev libopenblas-dev libtinyobjloader-dev libtinygltf-dev
  libboost-program-options-dev doctest-dev libjemalloc-dev libssl-dev libcpp-httplib-dev
)
if [ "${FURROW_BENCHMARKS:-0}" = 1 ]; then packages+=(libopencv-dev); fi
# The Slurm test (ctest slurm.batch, tools/slurm/local_slurm.sh) starts a single-node Slurm of
# its own; FURROW_SLURM=0 leaves it out (the test then says it is skipped).
if [ "${FURROW_SLURM:-1}" = 1 ]; then packages+=(slurm-wlm munge); fi
# Node.js and npm for web/'s pinned packages (package-lock.json: the reference MikkTSpace and the
# Khronos glTF validator that the tests run, three.js that furrow's viewer embeds, playwright-core
# for its browser test); a Node already on the PATH is used as is. FURROW_WEB=0 leaves them out
# (the tests that need them then say they are skipped; furrow has no viewer).
# Debian's chromium for the viewer's browser test (ctest cli.view, headless, WebGL by SwiftShader).
web=${FURROW_WEB:-1}
if [ "$web" = 1 ] && ! { command -v node && command -v npm; } > /dev/null 2>&1; then
  packages+=(nodejs npm)
fi
if [ "$web" = 1 ]; then packages+=(chromium); fi
# A compiler asked for by name: clang through CXX or CMAKE_CXX_COMPILER in CMAKE_ARGS.
# (its sanitizer and libFuzzer runtimes, and llvm-symbolizer for readable reports, are only
# recommended by Debian's clang, which --no-install-recommends leaves out).
case "${CXX:-} ${CMAKE_ARGS:-}" in *clang*) packages+=(clang libclang-rt-dev llvm) ;; esac

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "install.sh: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" = 0 ] || sudo=sudo
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install.sh: all Debian packages present"
fi

# web/'s packages exactly as the lockfile pins them, installed again only when it changed.
if [ "$web" = 1 ]; then
  stamp=web/node_modules/.furrow-lock-sha256
  want=$(sha256sum web/package-lock.json | cut -d' ' -f1)
  if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo "install.sh: npm ci in web/ (package-lock.json)"
    npm ci --prefix web --no-audit --no-fund --loglevel=error
    echo "$want" > "$stamp"
  else
    echo "install.sh: web/ packages present"
  fi
fi

build_dir=${BUILD_DIR:-build}
bench=OFF
[ "${FURROW_BENCHMARKS:-0}" = 1 ] && bench=ON
# shellcheck disable=SC2086
cmake -S . -B "$build_dir" -G Ninja -DFURROW_BUILD_BENCHMARKS=$bench ${CMAKE_ARGS:-}
cmake --build "$build_dir" -j "$(nproc)"
echo "install.sh: built $build_dir/tools/furrow"
