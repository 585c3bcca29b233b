#!/usr/bin/env bash
# The release build profile, chosen by measurement: for each candidate profile, the time of a
# clean build of the Python extension (what `scripts/install.sh` compiles) and the instruction
# count (callgrind's Ir, load-independent) of the 57 groups from family starts
# (`family_speed --family 1`, one thread), side by side with the ratio to the first profile.
#
#   bench/bench_build_profile.sh            every candidate
#   bench/bench_build_profile.sh NAME...    the named candidates only (the first is the reference)
#
# Each candidate builds in its own target folder under $BUILD_PROFILE_SCRATCH (default
# /tmp/dgp-build-profile), from an empty one: a build time measured over warm artefacts would
# hide what a fresh clone pays. The crates' sources are downloaded once, before the first build.
set -euo pipefail
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
scratch=${BUILD_PROFILE_SCRATCH:-/tmp/dgp-build-profile}
cd "$root"

# Candidate profiles: overrides of [profile.release] given to cargo with --config.
declare -A candidates=(
    [fat-units1]='profile.release.lto="fat" profile.release.codegen-units=1'
    [thin-units1]='profile.release.lto="thin" profile.release.codegen-units=1'
    [nolto-units1]='profile.release.lto=false profile.release.codegen-units=1'
    [nolto-units16]='profile.release.lto=false profile.release.codegen-units=16'
    [thin-units16]='profile.release.lto="thin" profile.release.codegen-units=16'
    [nolto-engine1-deps16]='profile.release.lto=false profile.release.codegen-units=16 profile.release.package.continuation.codegen-units=1 profile.release.package.dgp-core.codegen-units=1'
)
order=(thin-units1 nolto-units16 nolto-engine1-deps16 thin-units16 nolto-units1 fat-units1)
[ $# -gt 0 ] && order=("$@")

cargo fetch -q
mkdir -p "$scratch"
printf '%-22s %18s %18s %8s\n' profile "build wall / CPU s" "Ir (57 groups)" ratio
reference=""
for name in "${order[@]}"; do
    overrides=${candidates[$name]:?unknown profile $name}
    config=()
    for o in $overrides; do config+=(--config "$o"); done
    target="$scratch/$name"
    rm -rf "$target"
    # wall time, and CPU time (user + system): the second moves less with the machine's load
    CARGO_TARGET_DIR="$target" /usr/bin/time -o "$scratch/$name.time" -f '%e %U %S' \
        cargo build --release -q --offline "${config[@]}" -p dgp-py --features pyo3/extension-module
    read -r wall user system <"$scratch/$name.time"
    build=$(awk -v w="$wall" -v u="$user" -v s="$system" 'BEGIN { printf "%.0f / %.0f", w, u + s }')
    CARGO_TARGET_DIR="$target" cargo build --release -q --offline "${config[@]}" -p dgp-core --example family_speed
    out="$target/callgrind.out"
    RAYON_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$out" \
        "$target/release/examples/family_speed" --family 1 >/dev/null 2>"$target/valgrind.log"
    ir=$(awk '/^(summary|totals):/ { print $2; exit }' "$out")
    [ -n "$reference" ] || reference=$ir
    ratio=$(awk -v a="$reference" -v b="$ir" 'BEGIN { printf "%.4f", b / a }')
    printf '%-22s %18s %18s %8s\n' "$name" "$build" "$ir" "$ratio"
done
