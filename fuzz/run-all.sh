#!/usr/bin/env bash
# Fuzzes every target (or the ones named) for SECONDS each, one at a time, at the lowest CPU
# priority. Each run reads the committed corpus fuzz/corpus/<target>/ and grows its working
# corpus fuzz/corpus-raw/<target>/ (not committed; kept between runs). After the run the working
# corpus is minimised into fuzz/corpus/<target>/ (a greedy set cover of the edges, then at most
# MAX_FILES of them, default 60, the largest), and any crash input is copied to
# fuzz/regressions/<target>/, where the stable corpus test (crates/tractive/tests/fuzz_corpus.rs)
# replays it. Logs: fuzz/logs/<target>.log. Needs nightly and cargo-fuzz (`cargo install
# cargo-fuzz`). Exit status 1 if a target crashed.
#
# The targets are built once, at the start, and the campaign runs copies of the binaries: the
# tree may change during hours of fuzzing, and `cargo fuzz run` would rebuild the library (at
# nice 19, tens of minutes) at every call. FUZZ_BINARIES=DIR skips the build and runs the
# binaries already in DIR (for example a campaign's copies, to finish it).
#
# Usage: fuzz/run-all.sh [SECONDS] [TARGET...]     (default 1800 s, all six targets)
set -uo pipefail
cd "$(dirname "$0")"
unset CARGO_TARGET_DIR # the fuzz build (nightly, sanitizer flags) keeps its own fuzz/target
secs=${1:-1800}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(vehicle_toml cycle_csv measurement_csv bench_toml rig_toml xil_bench_toml)
mkdir -p logs
bins=${FUZZ_BINARIES:-}
if [ -z "$bins" ]; then
    nice -n 19 cargo +nightly fuzz build || exit 2
    bins=$(mktemp -d)
    for t in "${targets[@]}"; do cp "target/x86_64-unknown-linux-gnu/release/$t" "$bins/" || exit 2; done
    echo "== built at $(git rev-parse --short HEAD)$(git diff --quiet HEAD -- .. || echo ' (with uncommitted changes)'); binaries in $bins"
fi
status=0
for t in "${targets[@]}"; do
    mkdir -p "corpus/$t" "corpus-raw/$t" "artifacts/$t" "regressions/$t"
    echo "== $t: ${secs} s from $(date -u +%H:%M:%S) UTC"
    if ! nice -n 19 "$bins/$t" -artifact_prefix="artifacts/$t/" -max_total_time="$secs" -timeout=10 \
        -print_final_stats=1 "corpus-raw/$t" "corpus/$t" >"logs/$t.log" 2>&1; then
        status=1
        echo "   $t: CRASH, see fuzz/logs/$t.log"
    fi
    for a in artifacts/"$t"/*; do
        [ -f "$a" ] && cp "$a" "regressions/$t/"
    done
    grep -E '^stat::(number_of_executed_units|average_exec_per_sec|slowest_unit_time_sec)' "logs/$t.log" | sed "s/^/   $t: /"
    min=$(mktemp -d)
    nice -n 19 "$bins/$t" -artifact_prefix="artifacts/$t/" -set_cover_merge=1 -use_counters=0 -use_cmp=0 \
        "$min" "corpus-raw/$t" "corpus/$t" >>"logs/$t.log" 2>&1 &&
        rm -rf "corpus/$t" && mv "$min" "corpus/$t"
    # Keep the committed corpus small: at most MAX_FILES (default 60), the largest (the most
    # complete files, which reach validation rather than a first syntax error).
    ls -S "corpus/$t" | tail -n +$((${MAX_FILES:-60} + 1)) | sed "s|^|corpus/$t/|" | xargs -r rm -f
    echo "   $t: committed corpus $(ls "corpus/$t" | wc -l) files, $(du -sk "corpus/$t" | cut -f1) KiB"
done
exit $status
