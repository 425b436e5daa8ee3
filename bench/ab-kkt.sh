#!/usr/bin/env bash
# The structured KKT solver of an older revision against the working tree's, in one process, their
# calls alternated (bench/ab_kkt.cpp): how a change to the solver's kernels is measured here, where
# runs minutes apart differ by more than such a change. Builds both copies of src/kkt/stage_ldlt.cpp
# with the project's flags under two namespaces, links them with the build's libraries (for the
# transcription that makes the KKT matrix), and runs the planar and the 3-D matrix.
# usage: bench/ab-kkt.sh OLD_REV [BUILD_DIR]   (BUILD_DIR default build/release, already built)
#        INTERVALS=N REPS=K bench/ab-kkt.sh ...  (defaults 300 and 300)
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: bench/ab-kkt.sh OLD_REV [BUILD_DIR]" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
build=${2:-$root/build/release}
[ -f "$build/src/liblunarsite_ocp.a" ] || { echo "ab-kkt: build $build first" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/old"
git -C "$root" archive "$1" src/kkt include | tar -x -C "$tmp/old"
cxx=${CXX:-c++}
flags="-O3 -DNDEBUG -fPIC -std=c++17 -Wall -Wextra -Wpedantic -Werror -isystem /usr/include/eigen3"
$cxx $flags -Dlunarsite=lunarsite_old -I"$tmp/old/src" -I"$tmp/old/include" -c "$tmp/old/src/kkt/stage_ldlt.cpp" -o "$tmp/old.o"
$cxx $flags -Dlunarsite=lunarsite_new -I"$root/src" -I"$root/include" -c "$root/src/kkt/stage_ldlt.cpp" -o "$tmp/new.o"
$cxx $flags -DOLD_STAGE_LDLT_HPP="\"$tmp/old/src/kkt/stage_ldlt.hpp\"" -DNEW_STAGE_LDLT_HPP="\"$root/src/kkt/stage_ldlt.hpp\"" \
  -I"$root/include" -I"$root/tests" -c "$root/bench/ab_kkt.cpp" -o "$tmp/ab.o"
$cxx -O3 "$tmp/ab.o" "$tmp/old.o" "$tmp/new.o" -o "$tmp/ab_kkt" -Wl,-rpath,"$build/src" \
  "$build/src/liblunarsite.a" "$build/src/liblunarsite_ocp.a" "$build/src/liblunarsite_kkt.so" \
  -lipopt -llapack -ldmumps_seq -lgfortran -lpthread
"$tmp/ab_kkt" planar "${INTERVALS:-300}" "${REPS:-300}"
"$tmp/ab_kkt" 3d "${INTERVALS:-300}" "${REPS:-300}"
