#!/bin/sh
# Whole-process time and peak memory of `prefilter render` against resvg's render path
# (examples/resvg_render.rs: usvg parse, resvg render, PNG), timed in alternation, on the
# shared scenes at 1024 and 2048 px wide. Prints the median wall time of RUNS runs of each,
# their ratio, and the peak resident memory of one run of each.
#
#   sh benches/process_vs_resvg.sh [RUNS] [THREADS]
#
# THREADS sets RAYON_NUM_THREADS for prefilter (default: all cores). Needs the shared test
# data in ../shared/fixtures/scenes.
set -eu
runs=${1:-11}
threads=${2:-}
here=$(cd "$(dirname "$0")/.." && pwd)
scenes="$here/../shared/fixtures/scenes"
cargo build --release --quiet --bin prefilter --example resvg_render
ours="$here/target/release/prefilter"
theirs="$here/target/release/examples/resvg_render"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT

# Wall seconds of one run of the command.
seconds() {
    start=$(date +%s.%N)
    "$@" >/dev/null 2>&1
    end=$(date +%s.%N)
    echo "$end - $start" | bc -l
}
median() { sort -n | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
peak_kb() { /usr/bin/time -f %M "$@" 2>&1 >/dev/null | tail -1; }

printf '%-24s %6s %10s %10s %7s %10s %10s\n' scene width ours_ms resvg_ms ratio ours_MB resvg_MB
for scene in tiger paper material_design_icons; do
    for width in 1024 2048; do
        svg="$scenes/$scene.svg"
        a=""; b=""
        i=0
        while [ $i -lt "$runs" ]; do
            a="$a $(RAYON_NUM_THREADS=$threads seconds "$ours" render "$svg" --width $width -o "$out/a.png")"
            b="$b $(seconds "$theirs" "$svg" "$out/b.png" $width)"
            i=$((i + 1))
        done
        ma=$(echo $a | tr ' ' '\n' | median)
        mb=$(echo $b | tr ' ' '\n' | median)
        ka=$(RAYON_NUM_THREADS=$threads peak_kb "$ours" render "$svg" --width $width -o "$out/a.png")
        kb=$(peak_kb "$theirs" "$svg" "$out/b.png" $width)
        printf '%-24s %6s %10.1f %10.1f %7.2f %10.1f %10.1f\n' "$scene" "$width" \
            "$(echo "$ma * 1000" | bc -l)" "$(echo "$mb * 1000" | bc -l)" \
            "$(echo "$ma / $mb" | bc -l)" "$(echo "$ka / 1024" | bc -l)" "$(echo "$kb / 1024" | bc -l)"
    done
done
