#!/usr/bin/env bash
# Installs lunarsite from BUILD_DIR into a temporary prefix, builds the consumer
# project against that install, and runs it.
set -euo pipefail
build_dir=$1; src_dir=$2; flags=${3:-}   # flags: e.g. the sanitizer flags of an instrumented build
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cmake --install "$build_dir" --prefix "$tmp/prefix" >/dev/null
terrain=OFF
if ls "$tmp"/prefix/lib*/cmake/lunarsite/lunarsiteTerrainTargets.cmake >/dev/null 2>&1; then terrain=ON; fi
cmake -S "$src_dir/tests/consumer" -B "$tmp/build" -G Ninja -DCMAKE_PREFIX_PATH="$tmp/prefix" -DLUNARSITE_CONSUMER_TERRAIN=$terrain \
      -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="$flags" >/dev/null
cmake --build "$tmp/build" >/dev/null
"$tmp/build/consumer" && "$tmp/build/consumer_geometry" && "$tmp/build/consumer_ocp"
if [ "$terrain" = ON ]; then "$tmp/build/consumer_terrain"; fi
