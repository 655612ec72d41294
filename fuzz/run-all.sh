#!/usr/bin/env bash
# Fuzzes every target (or the ones named) for SECONDS each, one at a time, at the lowest CPU
# priority; then minimises each corpus in place (`cargo fuzz cmin`) and copies any crash input
# to fuzz/regressions/<target>/, where the stable corpus test (crates/tractive/tests/
# fuzz_corpus.rs) replays it. Logs go to fuzz/logs/<target>.log. Needs nightly and cargo-fuzz
# (`cargo install cargo-fuzz`). Exit status 1 if any target found a crash.
#
# Usage: fuzz/run-all.sh [SECONDS] [TARGET...]     (default 1800 s, all targets)
set -uo pipefail
cd "$(dirname "$0")"
unset CARGO_TARGET_DIR # the fuzz build (nightly, sanitizer flags) keeps its own fuzz/target
secs=${1:-1800}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(vehicle_toml cycle_csv measurement_csv bench_toml rig_toml)
mkdir -p logs
nice -n 19 cargo +nightly fuzz build || exit 2
status=0
for t in "${targets[@]}"; do
    mkdir -p "corpus/$t" "artifacts/$t" "regressions/$t"
    echo "== $t: ${secs} s ($(date -u +%H:%M:%S) UTC)"
    if ! nice -n 19 cargo +nightly fuzz run "$t" "corpus/$t" -- \
        -max_total_time="$secs" -timeout=10 -print_final_stats=1 >"logs/$t.log" 2>&1; then
        status=1
        echo "   $t: CRASH, see fuzz/logs/$t.log"
    fi
    for a in artifacts/"$t"/*; do
        [ -f "$a" ] && cp "$a" "regressions/$t/"
    done
    grep -E '^stat::(number_of_executed_units|new_units_added)|^#[0-9]+ *DONE' "logs/$t.log" | sed "s/^/   $t: /"
    nice -n 19 cargo +nightly fuzz cmin "$t" "corpus/$t" >>"logs/$t.log" 2>&1
    echo "   $t: corpus now $(ls "corpus/$t" | wc -l) files, $(du -sk "corpus/$t" | cut -f1) KiB"
done
exit $status
