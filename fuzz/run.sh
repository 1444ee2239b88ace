#!/usr/bin/env bash
# Runs the fuzz targets for a fixed time each from fresh seed corpora and prints one summary
# line per target; exits 1 if any target found something (its input is saved under
# <build>/fuzz/artifacts/<target>/, its log in <build>/fuzz/<target>.log). See fuzz/README.md.
#
#   fuzz/run.sh [-t SECONDS] [-j PARALLEL] [-b BUILD_DIR] [-x TARGET]... [target ...]
#   (default: 30 s, 1, build-fuzz, every target; -x leaves one out)
set -euo pipefail
cd "$(dirname "$0")/.."
secs=30 jobs=1 build=build-fuzz
skip=()
while getopts t:j:b:x: o; do
  case $o in
    t) secs=$OPTARG ;;
    j) jobs=$OPTARG ;;
    b) build=$OPTARG ;;
    x) skip+=("fuzz_${OPTARG#fuzz_}") ;;
    *) exit 2 ;;
  esac
done
shift $((OPTIND - 1))
bin=$build/fuzz
if (($#)); then targets=("$@"); else mapfile -t targets < <(cd "$bin" && ls fuzz_* | grep -v '\.log$'); fi
for s in "${skip[@]}"; do
  for i in "${!targets[@]}"; do [[ ${targets[i]} == "$s" ]] && unset 'targets[i]'; done
done

seeds=$bin/seeds
rm -rf "$seeds"
"$bin/make_seeds" "${VOS_SHARED_DATA:-../shared/data}" "$seeds" > /dev/null
scratch=$(mktemp -d /dev/shm/vos-fuzz.XXXXXX 2> /dev/null || mktemp -d)
trap 'rm -rf "$scratch"' EXIT
export VOS_FUZZ_SCRATCH=$scratch
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}
# Leaks inside GDCM's JPEG codecs on corrupt streams are third-party and suppressed (the file says why).
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0}

one() {
  local t=${1#fuzz_}
  local corpus=$bin/corpus/$t artifacts=$bin/artifacts/$t/ log=$bin/$t.log
  mkdir -p "$corpus" "$artifacts"
  local args=(-max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -max_len=8192 -print_final_stats=1
              -artifact_prefix="$artifacts")
  if [[ -f fuzz/dict/$t.dict ]]; then args+=(-dict="fuzz/dict/$t.dict"); fi
  if [[ -f $seeds/$t.dict ]]; then args+=(-dict="$seeds/$t.dict"); fi  # generated (make_seeds)
  local dirs=("$corpus" "$seeds/$t")
  if [[ -d fuzz/seeds/$t ]]; then dirs+=("fuzz/seeds/$t"); fi
  local rc=0
  "$bin/fuzz_$t" "${args[@]}" "${dirs[@]}" > "$log" 2>&1 || rc=$?
  local execs cov ft
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | grep -o '[0-9]*$' || echo '?')
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo '?')
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo '?')
  local found
  found=$(find "$artifacts" -type f | wc -l)
  echo "fuzz_$t: ${secs} s, ${execs} execs, cov ${cov}, ft ${ft}, corpus $(ls "$corpus" | wc -l) files, findings ${found}, exit ${rc}"
  if ((rc != 0 || found != 0)); then
    # -B: a property check (fuzz_tf_json, fuzz_params) prints its reason just before the abort.
    grep -m1 -B20 -A25 -E 'ERROR: |runtime error|==ERROR|deadly signal|uncaught|Timeout|out-of-memory' "$log" || tail -30 "$log"
    return 1
  fi
}

status=0
running=0
for t in "${targets[@]}"; do
  one "$t" &
  running=$((running + 1))
  if ((running >= jobs)); then
    wait -n || status=1
    running=$((running - 1))
  fi
done
while ((running > 0)); do
  wait -n || status=1
  running=$((running - 1))
done
exit $status
