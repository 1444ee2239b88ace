#!/usr/bin/env bash
# Regenerates the table of docs/scale.md: time, peak memory and model size of
# `vos precompute` and of a cold `vos render` (model load + composition + first frame)
# against volume size, on the synthetic CT torso (phantom:body, generated, never stored) at
# its bone surface, plus the shared scans where present.
#
#   scripts/scale_table.sh [--vos build/vos] [--sizes "128x128x128 256x256x256 ..."] [--out DIR]
#                          [--threads N] [--lines CxL] [--sampling paper|profile] [--no-scans] [--keep]
#
# Every number is one whole-process cold run (/usr/bin/time: wall seconds, peak RSS), so the
# page faults of first-touched memory are included, as a user sees them. Prints the machine's
# load before and after: on a shared machine, rerun when it is quiet. Models are written to
# --out (default a temporary folder, removed at the end unless --keep).
set -euo pipefail
vos=build/vos
sizes="128x128x128 256x256x256 512x512x256 512x512x512 1024x1024x512"
out=""
threads=0
config="8x8"
keep=0
sampling=""
scans=1
while [[ $# -gt 0 ]]; do
  case "$1" in
    --vos) vos=$2; shift 2 ;;
    --sizes) sizes=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --lines) config=$2; shift 2 ;;
    --keep) keep=1; shift ;;
    --sampling) sampling=$2; shift 2 ;;
    --no-scans) scans=0; shift ;;
    *) echo "scale_table.sh: unknown argument $1" >&2; exit 1 ;;
  esac
done
cones=${config%x*}
lines=${config#*x}
if [[ -z "$out" ]]; then out=$(mktemp -d); [[ $keep -eq 1 ]] || trap 'rm -rf "$out"' EXIT; fi
mkdir -p "$out"
data=${VOS_SHARED_DATA:-$(dirname "$0")/../../shared/data}
tflags=()
[[ $threads -gt 0 ]] && tflags=(--threads "$threads")
sflags=()
[[ -n $sampling ]] && sflags=(--sampling "$sampling")

echo "machine: $(nproc) cores, $(free -g | awk '/Mem:/ {print $2}') GiB; load before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "vos: $("$vos" --version); ${config} lines; sampling: ${sampling:-the default}; threads: ${threads:-all}"
echo
echo "| volume | voxels | surface | vertices | samples | precompute s | precompute peak RSS | model MB | render s | render peak RSS |"
echo "|---|---|---|---|---|---|---|---|---|---|"

# run NAME INPUT ISO TF [extra flags...]
run() {
  local name=$1 input=$2 iso=$3 tf=$4; shift 4
  local model="$out/$name.vos" log="$out/$name.log"
  /usr/bin/time -f "%e %M" -o "$out/$name.time" "$vos" "${tflags[@]}" precompute "$input" --iso "$iso" \
    --cones "$cones" --lines "$lines" "${sflags[@]}" "$@" -o "$model" > "$log" 2> /dev/null
  read -r ptime prss < "$out/$name.time"
  /usr/bin/time -f "%e %M" -o "$out/$name.rtime" "$vos" --quiet "${tflags[@]}" render "$model" --tf "$tf" \
    --size 1024x1024 -o "$out/$name.png" > /dev/null
  read -r rtime rrss < "$out/$name.rtime"
  local dims vertices samples
  dims=$(awk '/^input/ {print $3}' "$log")
  vertices=$(awk '/^surface/ {for (i = 1; i <= NF; ++i) if ($i == "vertices,") v = $(i - 1); print v}' "$log" | tail -1)
  samples=$(awk '/^samples/ {print $2}' "$log")
  local voxels
  voxels=$(echo "$dims" | awk -Fx '{printf "%.1f M", $1 * $2 * $3 / 1e6}')
  printf "| %s (%s) | %s | iso %s | %s | %s | %.1f | %.0f MiB | %.0f | %.1f | %.0f MiB |\n" "$name" "$dims" "$voxels" "$iso" \
    "$vertices" "$samples" "$ptime" "$((prss / 1024))" "$(du -m "$model" | cut -f1)" "$rtime" "$((rrss / 1024))"
  [[ $keep -eq 1 ]] || rm -f "$model"
}

for s in $sizes; do
  run "body-$s" "phantom:body:$s" 150.5 ct-bone
done
if [[ $scans -eq 1 && -f "$data/stent_128x128x256_uint8.raw.gz" ]]; then
  run stent "$data/stent_128x128x256_uint8.raw.gz" 16.5 ct-soft-tissue
fi
if [[ $scans -eq 1 && -d "$data/dicom/ct_head_phantom_philips_1mm" ]]; then
  run head-1mm "$data/dicom/ct_head_phantom_philips_1mm" -500.5 ct-bone
fi
echo
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
