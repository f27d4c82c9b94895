#!/usr/bin/env bash
# Where a time step's work goes: instruction counts (callgrind) of a driver scene, SPH-i at its
# defaults against textbook SPH, with one variant per difference between them, so that each
# difference is the subtraction of two rows. Instructions, not seconds: they are exact and
# repeatable on this noisy machine, and the total ratio can be checked against the timed one
# (docs/validation.md).
#
#   bash benches/step_breakdown.sh            # the Taylor–Green table of docs/bench-steps.md
#   bash benches/step_breakdown.sh dam-break  # the dam-break table of docs/bench-steps.md
#   bash benches/step_breakdown.sh taylor-green-3d  # the 3D table of docs/bench-steps.md (sph3d)
#
# Needs valgrind. Builds the driver with line tables into target/prof (release profile), or into
# $CARGO_TARGET_DIR when set (e.g. for RUSTFLAGS="-C target-cpu=x86-64-v3" beside the default).
set -euo pipefail
cd "$(dirname "$0")/.."
target=${CARGO_TARGET_DIR:-target/prof}
scene=${1:-taylor-green}
driver=sph2d
[ "$scene" = taylor-green-3d ] && driver=sph3d
CARGO_PROFILE_RELEASE_DEBUG=line-tables-only CARGO_TARGET_DIR=$target \
    cargo build --release --example $driver >&2
bin=$target/release/examples/$driver
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# name | label | evaluations per step | driver arguments
case $scene in
taylor-green)
    t_end=0.03
    variants=(
        "tb-mid|textbook, midpoint (the baseline)|2|--baseline --filter rational-9 --hdx 3 --remesh 1"
        "tb-sym|textbook, symplectic|3|--baseline --filter rational-9 --hdx 3 --remesh 1 --integrator symplectic"
        "i0-paper|SPH-i n = 0, paper operators (adds the FIT)|3|--order 0 --hdx 3 --scheme paper"
        "i0-adj|SPH-i n = 0, adjoint (adds the ⟨Q⟩ pass)|3|--order 0 --hdx 3"
        "i1-mid|SPH-i n = 1, adjoint, midpoint|2|--integrator midpoint"
        "i1|SPH-i n = 1, adjoint, symplectic (the default)|3|"
    )
    caption="Taylor–Green, rational-9 (G₉), h/Δx = 3, 32 × 32 particles, remeshed every step, to t = $t_end"
    ;;
dam-break)
    t_end=0.02
    variants=(
        "tb|textbook, h/Δx 1.5, midpoint (the scene's default, the baseline)|2|--resolution 20"
        "tb-h3|textbook, h/Δx 3 (SPH-i's support and walls)|2|--resolution 20 --hdx 3"
        "tb-h3-sym|textbook, h/Δx 3, symplectic|3|--resolution 20 --hdx 3 --integrator symplectic"
        "i1|SPH-i n = 1, dynamic walls κ = 2, h/Δx 3, symplectic, hydrostatic diffusion δ = 0.1 (the default at n = 1)|3|--order 1 --resolution 20"
        "i1-d0|SPH-i n = 1 without diffusion (δ = 0, the default before)|3|--order 1 --resolution 20 --diffusion 0"
        "i1-h2|SPH-i n = 1 at h/Δx 2|3|--order 1 --resolution 20 --hdx 2"
        "tb-reuse|textbook, neighbour lists kept across steps|2|--resolution 20 --reuse-neighbours"
        "i1-reuse|SPH-i n = 1, neighbour lists kept across steps|3|--order 1 --resolution 20 --reuse-neighbours"
    )
    caption="the dam break, Wendland C6, N = 20, to t = $t_end s"
    ;;
taylor-green-3d)
    # sph3d has one integrator per scheme (textbook midpoint, SPH-i symplectic): the integrator
    # and the passes are one difference here. At 16³ the support (radius 6Δx at h/Δx 3) is 3/8
    # of the box, the least the driver accepts; three steps of SPH-i, the first with the one
    # neighbour build of a remeshed run.
    t_end=0.06
    variants=(
        "tb-c6|textbook, Wendland C6, h/Δx 1.5, midpoint, not remeshed (the driver's --baseline)|2|--resolution 16 --baseline"
        "tb-mid|textbook, G₉, h/Δx 3, midpoint, remeshed|2|--resolution 16 --baseline --filter rational-9 --hdx 3 --remesh 1"
        "i0|SPH-i n = 0, h/Δx 3, adjoint, symplectic|3|--resolution 16 --order 0 --hdx 3"
        "i1|SPH-i n = 1, adjoint, symplectic (the default)|3|--resolution 16"
    )
    caption="3D Taylor–Green (Re 1600), 16³ particles, to t = $t_end"
    ;;
*)
    echo "unknown scene $scene (taylor-green, dam-break or taylor-green-3d)" >&2
    exit 2
    ;;
esac

inclusive() { # file, pattern → the inclusive count of the first matching function
    grep -E "$2" "$1" | head -1 | awk '{gsub(",", "", $1); print $1}'
}

echo "| configuration | steps | per step, M instr. | of which: evaluations | weights w_ij V_j | FIT | remeshing | neighbour rebuild | per evaluation | ratio to the baseline step | ratio over the same time |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
base=""
base_total=""
for v in "${variants[@]}"; do
    IFS='|' read -r name label evals args <<<"$v"
    # shellcheck disable=SC2086 # the arguments are words
    valgrind --tool=callgrind --callgrind-out-file="$work/$name.cg" "$bin" "${scene%-3d}" $args \
        --t-end "$t_end" --outputs 1 --out "$work/$name" >"$work/$name.txt" 2>/dev/null
    callgrind_annotate --inclusive=yes "$work/$name.cg" >"$work/$name.ann" 2>/dev/null
    steps=$(grep -oE '[0-9]+ steps' "$work/$name.txt" | head -1 | awk '{print $1}')
    step=$(inclusive "$work/$name.ann" '::step_with \[')
    eval_=$(inclusive "$work/$name.ann" '::evaluate \[')
    weigh=$(inclusive "$work/$name.ann" 'src/ops/weights.rs:.*>::weigh$' || true)
    fit=$(inclusive "$work/$name.ann" 'src/ops/filtering.rs:.*>::fit_weighted$' || true)
    remesh=$(inclusive "$work/$name.ann" 'remesh::remesh_at_walls \[' || true)
    rebuild=$(inclusive "$work/$name.ann" '::rebuild_neighbours \[' || true)
    # shellcheck disable=SC2016 # awk's own variables
    read -r per_step total < <(awk -v step="$step" -v rm="${remesh:-0}" -v steps="$steps" \
        'BEGIN { print (step + rm) / steps / 1e6, (step + rm) / 1e6 }')
    base=${base:-$per_step}
    base_total=${base_total:-$total}
    awk -v label="$label" -v steps="$steps" -v s="$per_step" -v total="$total" -v ev="$eval_" \
        -v fit="${fit:-0}" -v weigh="${weigh:-0}" -v rm="${remesh:-0}" -v rb="${rebuild:-0}" \
        -v evals="$evals" -v base="$base" -v base_total="$base_total" 'BEGIN {
        printf "| %s | %d | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.2f | %.2f |\n", label,
            steps, s, ev / steps / 1e6, weigh / steps / 1e6, fit / steps / 1e6, rm / steps / 1e6,
            rb / steps / 1e6, ev / steps / evals / 1e6, s / base, total / base_total
    }'
done
echo
echo "$caption; millions of instructions per step (the driver's step plus its remeshing); the last column compares the instructions to the same simulated time."
