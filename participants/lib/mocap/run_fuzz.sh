#!/usr/bin/env bash
# Builds the mocap parser fuzzers with clang (libFuzzer + ASan + UBSan), writes a seed corpus of
# valid datagrams from the encoders, and runs each fuzzer for a bounded time. Exits non-zero on
# any crash, sanitizer report, leak, timeout or build failure. Run by ctest (test mocap_fuzz).
# usage: run_fuzz.sh CLANGXX SOURCE_ROOT WORK_DIR SECONDS [EIGEN_INCLUDE_DIRS (;-separated)]
set -euo pipefail
cxx=$1 root=$2 work=$3 seconds=$4 eigen=${5:-/usr/include/eigen3}
core="$root/participants/lib/mocap"
srcs=("$core/parse_result.cpp" "$core/pose.cpp" "$core/vicon.cpp" "$core/natnet.cpp")
flags=(-std=c++17 -O1 -g -I"$root" -fno-omit-frame-pointer)
IFS=';' read -r -a eigen_dirs <<<"$eigen"
for d in "${eigen_dirs[@]}"; do flags+=(-I"$d"); done
san=(-fsanitize=address,undefined -fno-sanitize-recover=all)

mkdir -p "$work"
rm -rf "$work/seeds" "$work/corpus" "$work/artifacts"
mkdir -p "$work/seeds/vicon" "$work/seeds/natnet" "$work/corpus/vicon" "$work/corpus/natnet" "$work/artifacts"

# One compile at a time (ctest runs other tests beside this one on 2 cores).
"$cxx" "${flags[@]}" "${san[@]}" -fsanitize=fuzzer "$core/fuzz_vicon.cpp" "${srcs[@]}" -o "$work/fuzz_vicon"
"$cxx" "${flags[@]}" "${san[@]}" -fsanitize=fuzzer "$core/fuzz_natnet.cpp" "${srcs[@]}" -o "$work/fuzz_natnet"
"$cxx" "${flags[@]}" "${san[@]}" "$core/fuzz_seed_corpus.cpp" "${srcs[@]}" -o "$work/fuzz_seed_corpus"

"$work/fuzz_seed_corpus" "$work/seeds/vicon" "$work/seeds/natnet"

status=0
run() {  # name max_len
  local name=$1 max_len=$2 log="$work/$1.log"
  echo "== $name: ${seconds}s"
  if ! "$work/$name" -max_total_time="$seconds" -max_len="$max_len" -timeout=5 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$work/artifacts/$name-" \
      "$work/corpus/${name#fuzz_}" "$work/seeds/${name#fuzz_}" >"$log" 2>&1; then
    echo "FAILED: $name (log: $log)"
    tail -n 60 "$log"
    status=1
  fi
  grep -E "stat::number_of_executed_units|stat::average_exec_per_sec|stat::peak_rss_mb|cov:" "$log" | tail -n 4 || true
}
run fuzz_vicon 2048
run fuzz_natnet 8192
exit $status
