#!/bin/bash
# Where lavapipe's JIT-compiled kernels spend their time, instruction by instruction. lavapipe has no
# switch that prints the machine code it generates, so this samples the running process with
# `perf record` (software clock, no hardware counters needed), dumps the anonymous executable
# mappings (the JIT code) with gdb while it runs, and leaves both for bench/jit_hotspots.py.
# Needs perf and gdb (apt-get install -y linux-perf gdb). Usage:
#   bench/lavapipe_jit_profile.sh OUT_DIR BINARY [ARGS...]
# e.g. bench/lavapipe_jit_profile.sh /tmp/prof target/release/deps/default_style-<hash> --only=transform384 --runs=100
# The binary must run for longer than PROFILE_DELAY seconds (default 15, after its pipelines compile).
set -euo pipefail
out=$1
shift
bin=$1
rm -rf "$out"
mkdir -p "$out"
perf record -e cpu-clock -F 4000 -o "$out/perf.data" "$@" > "$out/run.txt" 2>&1 &
sleep "${PROFILE_DELAY:-15}"
pid=$(pgrep -f "^$bin" | head -1)
awk '$2 ~ /x/ && $6 == ""' "/proc/$pid/maps" > "$out/maps.txt"
args=()
while read -r range _; do
    args+=(-ex "dump memory $out/jit_${range%-*}.bin 0x${range%-*} 0x${range#*-}")
done < "$out/maps.txt"
gdb -p "$pid" -batch "${args[@]}" > "$out/gdb.txt" 2>&1
wait
perf script -i "$out/perf.data" -F ip > "$out/ips.txt" 2>/dev/null
echo "wrote $out; next: python3 bench/jit_hotspots.py $out"
