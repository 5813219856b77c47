#!/usr/bin/env bash
# Fuzzes every parser of user files (fuzz/, cargo-fuzz on the nightly toolchain).
#
#   scripts/fuzz.sh                 each target for 1,000,000 executions or 600 s, then a table
#   scripts/fuzz.sh --smoke         each target for 10 s (what CI runs)
#   scripts/fuzz.sh --runs N --seconds S [TARGET ...]
#
# Limits per input: 1 s (-timeout) and 1 GiB (-rss_limit_mb). A crash, panic, timeout or
# out-of-memory stops the target and leaves the input in fuzz/artifacts/<target>/; this script then
# exits non-zero. Seeds come from `cargo run --example fuzz_seeds` (small files made by the
# project's own writers), merged into fuzz/corpus/<target>/.
set -euo pipefail
cd "$(dirname "$0")/.."

runs=1000000
seconds=600
targets=()
while [ $# -gt 0 ]; do
    case "$1" in
        --smoke) runs=100000000; seconds=10 ;;
        --runs) runs="$2"; shift ;;
        --seconds) seconds="$2"; shift ;;
        *) targets+=("$1") ;;
    esac
    shift
done
[ ${#targets[@]} -gt 0 ] || targets=(ply gltf safetensors checkpoint stylos_config rgbd_folder image exr_depth)

if ! cargo +nightly --version >/dev/null 2>&1; then
    echo "error: the nightly toolchain is needed (rustup toolchain install nightly)" >&2
    exit 1
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
    echo "installing cargo-fuzz"
    cargo install --locked --quiet cargo-fuzz
fi

cargo run --quiet --example fuzz_seeds -- fuzz/corpus
(cd fuzz && cargo +nightly fuzz build -s none -O)

failed=0
table="| target | executions | seconds | result |\n|---|---|---|---|\n"
for t in "${targets[@]}"; do
    log="fuzz/artifacts/$t.log"
    mkdir -p fuzz/artifacts
    start=$(date +%s)
    if (cd fuzz && cargo +nightly fuzz run -s none -O "$t" -- -runs="$runs" \
        -max_total_time="$seconds" -timeout=1 -rss_limit_mb=1024 -print_final_stats=1) >"$log" 2>&1; then
        result="no findings"
    else
        result="FINDING: $(grep -m1 -E 'ERROR: libFuzzer|panicked at' "$log" || echo "exit $?") (see $log)"
        failed=1
    fi
    execs=$(grep -m1 'stat::number_of_executed_units' "$log" | awk '{print $2}')
    table+="| $t | ${execs:-?} | $(( $(date +%s) - start )) | $result |\n"
    echo "$t: ${execs:-?} executions, $result"
done
printf "\n%b" "$table"
exit $failed
