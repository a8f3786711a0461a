#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang, ASan + UBSan, in build/fuzz/) and runs each for a while
# over a scratch copy of its seed corpus (tests/fuzz/corpus/TARGET; nothing is written back). Fails, naming
# the target and the saved input, on any crash, leak, timeout, out-of-memory or sanitizer report; the inputs
# are kept in build/fuzz/findings/TARGET/.
# Usage: scripts/fuzz.sh [-t SECONDS] [TARGET...]   (default: 30 s each, every target; JETSIM_FUZZ_SECONDS
#        sets the default). Extra libFuzzer flags: JETSIM_FUZZ_FLAGS="-max_len=100000 ...".
set -uo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build="$root/build/fuzz"
seconds=${JETSIM_FUZZ_SECONDS:-30}
all_targets=(fuzz_protocol fuzz_scenario fuzz_model fuzz_replay)

targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    -t) seconds=$2; shift 2 ;;
    -h | --help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -eq 0 ] && targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  if [[ ! " ${all_targets[*]} " == *" $t "* ]]; then
    echo "fuzz: unknown target '$t' (targets: ${all_targets[*]})" >&2
    exit 2
  fi
done
if ! [[ "$seconds" =~ ^[0-9]+$ ]] || [ "$seconds" -lt 1 ]; then
  echo "fuzz: the run time must be a whole number of seconds ≥ 1 (got '$seconds')" >&2
  exit 2
fi

if ! command -v clang++ >/dev/null 2>&1; then
  echo "fuzz: clang++ is missing (Debian packages clang and libclang-rt-14-dev; scripts/setup.sh lists them)" >&2
  exit 1
fi
if [ ! -f "$build/CMakeCache.txt" ]; then
  nice -n 10 cmake -S "$root" -B "$build" -DJETSIM_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ >/dev/null || exit 1
fi
# built in the background of other work: nice, and the output only when it fails
if ! build_log=$(nice -n 10 cmake --build "$build" -j "$(nproc)" --target "${targets[@]}" 2>&1); then
  echo "$build_log" | tail -40
  echo "fuzz: building the fuzz targets failed" >&2
  exit 1
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/jetsim-fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT
passed=0
failed=0
running=0
for t in "${targets[@]}"; do
  dir="$work/$t"
  mkdir -p "$dir/corpus" "$dir/artifacts"
  cp -r "$root/tests/fuzz/corpus/$t/." "$dir/corpus/"
  flags=(-max_total_time="$seconds" -detect_leaks=1 -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
    -artifact_prefix="$dir/artifacts/")
  [ -f "$root/tests/fuzz/$t.dict" ] && flags+=(-dict="$root/tests/fuzz/$t.dict")
  # shellcheck disable=SC2206
  flags+=(${JETSIM_FUZZ_FLAGS:-})
  # stdin is closed: a loader pointed at /dev/stdin must not wait for a terminal
  # the target's scratch files go to $dir too, so that nothing is left behind by a crash
  # the targets run side by side, as many at a time as there are cores; each leaves its exit status in a file
  ( (cd "$dir" && TMPDIR="$dir" nice -n 10 "$build/$t" "${flags[@]}" corpus) >"$dir/log" 2>&1 </dev/null
    echo $? >"$dir/status" ) &
  running=$((running + 1))
  if [ "$running" -ge "$(nproc)" ]; then
    wait -n
    running=$((running - 1))
  fi
done
wait
for t in "${targets[@]}"; do
  dir="$work/$t"
  status=$(cat "$dir/status" 2>/dev/null || echo 1)
  mkdir -p "$build/logs" && cp "$dir/log" "$build/logs/$t.log"
  artifacts=("$dir"/artifacts/*)
  if [ "$status" -ne 0 ] || [ -e "${artifacts[0]}" ]; then
    failed=$((failed + 1))
    grep -E "ERROR: |SUMMARY: |runtime error|jetsim fuzz finding|==[0-9]+==" "$dir/log" | head -20 >&2
    keep="$build/findings/$t"
    mkdir -p "$keep"
    saved=()
    for a in "${artifacts[@]}"; do
      [ -e "$a" ] || continue
      cp "$a" "$keep/" && saved+=("$keep/$(basename "$a")")
    done
    echo "fuzz: $t FAILED (exit $status); input: ${saved[*]:-none saved}; log: $build/logs/$t.log" \
      "(replay: $build/$t INPUT)" >&2
  else
    passed=$((passed + 1))
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log")
    last=$(grep -E '^#[0-9]+' "$dir/log" | tail -1 | grep -oE '(cov|ft|corp): [0-9/a-zA-Z]+' | tr '\n' ' ')
    echo "fuzz: $t clean: ${runs:-?} inputs in ${seconds} s; ${last:-no stats}"
  fi
done
echo "fuzz: $passed passed, $failed failed"
[ "$failed" -eq 0 ]
