#!/usr/bin/env bash
# Usage: fuzz/fuzz-for.sh TARGET [SECONDS [LIBFUZZER-OPTION...]]   (default 600 s)
# Fuzzes TARGET for SECONDS of wall time in total, restarting libFuzzer after
# a crash, timeout or OOM (the reproducer stays in fuzz/artifacts/TARGET/),
# so that a finding does not cut the session short. Logs go to
# fuzz/logs/TARGET-<n>.log; the summary line counts executions over all runs.
# The target is built once (`cargo fuzz build`), and the binary is then run
# exactly as `cargo fuzz run TARGET corpus/TARGET seeds/TARGET -- ...` runs
# it, so that restarts fuzz the same build even while src/ is being edited.
set -u
cd "$(dirname "$0")"
target=$1
total=${2:-600}
shift; shift
mkdir -p "corpus/$target" "seeds/$target" logs
cp -n seeds/"$target"/* "corpus/$target/" 2>/dev/null
# FUZZ_NO_BUILD=1 reuses the binary of the last `cargo fuzz build`.
if [ -z "${FUZZ_NO_BUILD:-}" ]; then
    CARGO_BUILD_JOBS=1 nice -n 19 cargo +nightly fuzz build "$target" >"logs/$target.build.log" 2>&1 ||
        { echo "build failed, see logs/$target.build.log"; exit 1; }
fi
mkdir -p "artifacts/$target" bin
cp -p "target/x86_64-unknown-linux-gnu/release/$target" "bin/$target"
echo "binary of $(date -u -r "bin/$target" +%FT%TZ), built from $(git -C .. rev-parse --short HEAD) plus the working tree's edits"
spent=0 execs=0 runs=0 findings=0
while :; do
    left=$(( total - spent ))
    [ "$left" -le 5 ] && break
    runs=$((runs + 1))
    log="logs/$target-$runs.log"
    t0=$(date +%s)
    nice -n 19 "bin/$target" -artifact_prefix="artifacts/$target/" "corpus/$target" "seeds/$target" \
        -max_total_time="$left" -rss_limit_mb=2048 -timeout=20 -print_final_stats=1 "$@" >"$log" 2>&1
    rc=$?
    spent=$(( spent + $(date +%s) - t0 ))
    n=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)
    execs=$((execs + ${n:-0}))
    if grep -q 'Test unit written to\|==ERROR\|ERROR: libFuzzer' "$log"; then
        findings=$((findings + 1))
        grep -m3 'panicked at\|Test unit written to\|ERROR: libFuzzer' "$log"
    elif [ "$rc" -ne 0 ]; then
        echo "libFuzzer exited with $rc without a finding, see $log"; break
    fi
done
echo "$target: $execs executions in $spent s of fuzzing, $runs libFuzzer run(s), $findings finding(s)"
