#!/usr/bin/env bash
# How a VoS model's ray-end rule (and profile tolerance) changes its pictures against what
# users compare them with: `vos dvr` of the whole volume (not the DVR reference, which follows
# the model's own ray ends), for the six shared scans of scripts/fidelity_results.sh. For every
# variant — a first-exit `--outside-tolerance` or `--ray-end last`, optionally with a
# `--profile-tolerance` — it precomputes the 8×8 model with otherwise default flags, renders
# VIEWS views with `vos render`'s defaults and `vos dvr` of the same TF and cameras, and prints
# one markdown row: mean PSNR and SSIM of `vos compare` (over black), the same against the DVR
# reference (`vos evaluate`, the same views), knots and file size. docs/fidelity.md ("Ray ends",
# "Profile tolerance") holds runs of it.
#
# Usage: scripts/ray_end_sweep.sh [variant ...]   (default: first:1 first:2 first:3 last:2)
#   variant = first:D[:T] (first exit, tolerance D voxel diagonals) or last:D[:T] (last exit);
#   T: --profile-tolerance (default: precompute's own)
#   BUILD=build, DATA=../shared/data, OUT=out/ray_ends, VIEWS=4 (at least 2), SIZE=256,
#   SCANS="stent chest kiwi tooth headsq colin27"
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build}
DATA=${DATA:-../shared/data}
OUT=${OUT:-out/ray_ends}
VIEWS=${VIEWS:-4}
SIZE=${SIZE:-256}
VOS="$BUILD/vos"
[[ -x "$VOS" ]] || { echo "ray_end_sweep: $VOS not found (build first: ninja -C $BUILD)" >&2; exit 1; }
[[ -d "$DATA" ]] || { echo "ray_end_sweep: shared data folder $DATA not found" >&2; exit 1; }
((VIEWS >= 2)) || { echo "ray_end_sweep: VIEWS must be 2 or more (numbered pictures)" >&2; exit 1; }
VARIANTS=("$@")
((${#VARIANTS[@]})) || VARIANTS=(first:1 first:2 first:3 last:2)
mkdir -p "$OUT"

# The scans of scripts/fidelity_results.sh (name | file | read flags | iso | TF | precompute flags).
# shellcheck source=scripts/fidelity_scans.sh
source scripts/fidelity_scans.sh
SCANS=${SCANS:-"stent chest kiwi tooth headsq colin27"}

echo "| scan | rays end | PSNR dB vs vos dvr | SSIM | PSNR dB vs DVR reference | SSIM | knots | file MiB |"
echo "|---|---|---|---|---|---|---|---|"
for row in "${FIDELITY_SCANS[@]}"; do
  IFS='|' read -r name file read iso tf extra <<< "$row"
  [[ " $SCANS " == *" $name "* ]] || continue
  src="$DATA/$file"
  [[ -f "$src" ]] || { echo "ray_end_sweep: $src not found" >&2; exit 1; }
  dvr="$OUT/${name}_dvr.png"
  for v in "${VARIANTS[@]}"; do
    IFS=':' read -r end tol ptol <<< "$v"
    [[ ("$end" == first || "$end" == last) && -n "$tol" ]] ||
      { echo "ray_end_sweep: variant '$v' is not first:D[:T] or last:D[:T]" >&2; exit 1; }
    m="$OUT/${name}_${end}_${tol}${ptol:+_p$ptol}.vos"
    pflag=()
    [[ -z "$ptol" ]] || pflag=(--profile-tolerance "$ptol")
    # shellcheck disable=SC2086  # read and extra are flag lists
    [[ -f "$m" ]] || "$VOS" -q precompute "$src" $read --iso "$iso" --cones 8 --lines 8 $extra \
      --ray-end "$end" --outside-tolerance "$tol" "${pflag[@]}" -o "$m"
    # The whole-volume DVR does not depend on the model's ray ends: made once per scan.
    [[ -f "${dvr%.png}_000.png" ]] || "$VOS" -q dvr "$m" --tf "$tf" --size "$SIZE" --views "$VIEWS" -o "$dvr"
    "$VOS" -q render "$m" --tf "$tf" --size "$SIZE" --views "$VIEWS" -o "${m%.vos}.png"
    scores=()
    for ((k = 0; k < VIEWS; ++k)); do
      n=$(printf '%03d' "$k")
      scores+=("$("$VOS" compare "${dvr%.png}_$n.png" "${m%.vos}_$n.png" --background 0,0,0 --json)")
    done
    "$VOS" -q evaluate "$m" --tf "$tf" --size "$SIZE" --views "$VIEWS" --select blend --json "${m%.vos}.json"
    knots=$("$VOS" info "$m" | sed -n 's/^rays .* rays, \([0-9]*\) \(knots\|samples\).*/\1/p')
    python3 - "$name" "$end" "$tol" "$ptol" "$knots" "$(stat -c %s "$m")" "${m%.vos}.json" "${scores[@]}" <<'EOF'
import json, sys
name, end, tol, ptol, knots, size, ev = sys.argv[1:8]
s = [json.loads(a) for a in sys.argv[8:]]
psnr = sum(x["psnr"] for x in s) / len(s)
ssim = sum(x["ssim"] for x in s) / len(s)
ref = json.load(open(ev))["configs"][0]["blend"]
label = ("first exit" if end == "first" else "last exit") + f", tolerance {tol}"
if ptol:
    label += f", profile tolerance {ptol}"
print(f"| {name} | {label} | {psnr:.2f} | {ssim:.3f} | {ref['mean_psnr']:.2f} | {ref['mean_ssim']:.3f} "
      f"| {int(knots) / 1e6:.1f} M | {int(size) / 2**20:.1f} |")
EOF
  done
done
