#!/usr/bin/env bash
# Where a time step's work goes: instruction counts (callgrind) of the driver's Taylor–Green
# vortex, SPH-i at its defaults against textbook SPH at the same filter, h/Δx and remeshing, with
# one variant per difference between them, so that each difference is the subtraction of two
# rows. Instructions, not seconds: they are exact and repeatable on this noisy machine, and the
# total ratio can be checked against the timed one (docs/validation.md).
#
#   bash benches/step_breakdown.sh            # prints the markdown table of docs/bench-steps.md
#
# Needs valgrind. Builds the driver with line tables into target/prof (release profile), or into
# $CARGO_TARGET_DIR when set (e.g. for RUSTFLAGS="-C target-cpu=x86-64-v3" beside the default).
set -euo pipefail
cd "$(dirname "$0")/.."
target=${CARGO_TARGET_DIR:-target/prof}
CARGO_PROFILE_RELEASE_DEBUG=line-tables-only CARGO_TARGET_DIR=$target \
    cargo build --release --example sph2d >&2
bin=$target/release/examples/sph2d
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
t_end=0.03

# name | label | evaluations per step | driver arguments
variants=(
    "tb-mid|textbook, midpoint (the baseline)|2|--baseline --filter rational-9 --hdx 3 --remesh 1"
    "tb-sym|textbook, symplectic|3|--baseline --filter rational-9 --hdx 3 --remesh 1 --integrator symplectic"
    "i0-paper|SPH-i n = 0, paper operators (adds the FIT)|3|--order 0 --hdx 3 --scheme paper"
    "i0-adj|SPH-i n = 0, adjoint (adds the ⟨Q⟩ pass)|3|--order 0 --hdx 3"
    "i1-mid|SPH-i n = 1, adjoint, midpoint|2|--integrator midpoint"
    "i1|SPH-i n = 1, adjoint, symplectic (the default)|3|"
)

inclusive() { # file, pattern → the inclusive count of the first matching function
    grep -E "$2" "$1" | head -1 | awk '{gsub(",", "", $1); print $1}'
}

echo "| configuration | steps | per step, M instr. | of which: evaluations | weights w_ij V_j | FIT | remeshing | per evaluation | ratio to the baseline step |"
echo "|---|---|---|---|---|---|---|---|---|"
base=""
for v in "${variants[@]}"; do
    IFS='|' read -r name label evals args <<<"$v"
    # shellcheck disable=SC2086 # the arguments are words
    valgrind --tool=callgrind --callgrind-out-file="$work/$name.cg" "$bin" taylor-green $args \
        --t-end "$t_end" --outputs 1 --out "$work/$name" >"$work/$name.txt" 2>/dev/null
    callgrind_annotate --inclusive=yes "$work/$name.cg" >"$work/$name.ann" 2>/dev/null
    steps=$(grep -oE '[0-9]+ steps' "$work/$name.txt" | head -1 | awk '{print $1}')
    step=$(inclusive "$work/$name.ann" '::step_with \[')
    eval_=$(inclusive "$work/$name.ann" '::evaluate \[')
    weigh=$(inclusive "$work/$name.ann" 'src/ops/weights.rs:.*>::weigh$' || true)
    fit=$(inclusive "$work/$name.ann" 'src/ops/filtering.rs:.*>::fit_weighted$' || true)
    remesh=$(inclusive "$work/$name.ann" 'remesh::remesh_at_walls \[')
    awk -v label="$label" -v steps="$steps" -v step="$step" -v ev="$eval_" -v fit="${fit:-0}" -v weigh="${weigh:-0}" \
        -v rm="$remesh" -v evals="$evals" -v base="$base" 'BEGIN {
        s = (step + rm) / steps / 1e6
        if (base == "") base = s
        printf "| %s | %d | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f |\n", label, steps, s,
            ev / steps / 1e6, weigh / steps / 1e6, fit / steps / 1e6, rm / steps / 1e6,
            ev / steps / evals / 1e6, s / base
    }'
    if [ -z "$base" ]; then
        base=$(awk -v step="$step" -v rm="$remesh" -v steps="$steps" 'BEGIN { print (step + rm) / steps / 1e6 }')
    fi
done
echo
echo "Taylor–Green, rational-9 (G₉), h/Δx = 3, 32 × 32 particles, remeshed every step, to t = $t_end; millions of instructions per step (the driver's step plus its remeshing)."
