#!/usr/bin/env bash
# Runs spherecast's fuzz targets for a bounded time and keeps what they find.
#
#   host/fuzz/run.sh                         # every target, FUZZ_SECONDS each (default 60)
#   FUZZ_SECONDS=600 host/fuzz/run.sh kernel # one target, longer
#
# Needs the nightly toolchain; installs cargo-fuzz when it is missing. Each
# target starts from its seeds (seeds/<target>/) and every input that ever
# failed (regressions/<target>/). A crash, timeout or out-of-memory input
# is copied into regressions/<target>/, where tests/fuzz_regressions.rs
# replays it under a plain `cargo test`, and the script exits non-zero.
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
seconds="${FUZZ_SECONDS:-60}"

if ! cargo +nightly fuzz --version >/dev/null 2>&1; then
    cargo install cargo-fuzz --locked
fi

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    targets=(kernel scene_file)
fi

status=0
for target in "${targets[@]}"; do
    corpus="$here/corpus/$target"
    artifacts="$here/artifacts/$target"
    kept="$here/regressions/$target"
    mkdir -p "$corpus" "$artifacts" "$kept"
    for seed in "$here/seeds/$target"/* "$kept"/*; do
        [ -f "$seed" ] && cp "$seed" "$corpus/"
    done
    log="$here/artifacts/$target.log"
    echo "fuzz: $target for ${seconds}s"
    if cargo +nightly fuzz run --fuzz-dir "$here" "$target" "$corpus" -- \
        -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
        -print_final_stats=1 >"$log" 2>&1; then
        grep -E '^(Done|stat::number_of_executed_units)' "$log" | sed "s/^/fuzz: $target: /" || true
    else
        status=1
        tail -n 40 "$log"
        for input in "$artifacts"/*; do
            [ -f "$input" ] || continue
            cp "$input" "$kept/"
            echo "fuzz: $target: kept $(basename "$input") in regressions/$target/"
        done
    fi
done
exit "$status"
