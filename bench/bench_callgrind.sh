#!/usr/bin/env bash
# Instruction count (callgrind's total Ir) of the 57 groups of a section-5.2 robot solved from
# family starts (`family_speed --family 1`, one thread). Instruction counts, unlike wall time,
# do not depend on the load of the machine, so two commits compare to within a fraction of 1 %.
#
#   bench/bench_callgrind.sh                 count of the working tree
#   bench/bench_callgrind.sh REV             count of commit REV
#   bench/bench_callgrind.sh REV_A REV_B     both counts and the ratio B / A
#
# A commit is exported (git archive) to a scratch folder and built there; the target folder is
# shared (CALLGRIND_TARGET, default target/callgrind) so that dependencies are built once.
set -euo pipefail
root=$(git -C "$(dirname "$0")" rev-parse --show-toplevel)
target=${CALLGRIND_TARGET:-$root/target/callgrind}
scratch=${CALLGRIND_SCRATCH:-${TMPDIR:-/tmp}/dgp-callgrind}

# Total Ir of the example built from source folder $1 (label $2).
count() {
    local src=$1 label=$2 out
    (cd "$src" && CARGO_TARGET_DIR="$target" cargo build --release -q -p dgp-core --example family_speed) >&2
    out="$scratch/callgrind.$label.out"
    RAYON_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$out" \
        "$target/release/examples/family_speed" --family 1 >&2 2>"$scratch/valgrind.$label.log"
    awk '/^(summary|totals):/ { print $2; exit }' "$out"
}

# Source folder of commit $1: an export of it under $scratch.
export_rev() {
    local rev sha dir
    rev=$1
    sha=$(git -C "$root" rev-parse --verify "$rev^{commit}")
    dir="$scratch/src-$sha"
    if [ ! -d "$dir" ]; then
        mkdir -p "$dir"
        git -C "$root" archive "$sha" | tar -x -C "$dir"
    fi
    echo "$dir"
}

mkdir -p "$scratch"
case $# in
    0)
        echo "working tree: $(count "$root" worktree) Ir"
        ;;
    1)
        echo "$1: $(count "$(export_rev "$1")" a) Ir"
        ;;
    2)
        a=$(count "$(export_rev "$1")" a)
        b=$(count "$(export_rev "$2")" b)
        echo "$1: $a Ir"
        echo "$2: $b Ir"
        awk -v a="$a" -v b="$b" -v ra="$1" -v rb="$2" 'BEGIN { printf "ratio %s / %s: %.4f\n", rb, ra, b / a }'
        ;;
    *)
        echo "usage: $0 [REV_A [REV_B]]" >&2
        exit 2
        ;;
esac
