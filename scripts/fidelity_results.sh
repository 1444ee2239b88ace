#!/usr/bin/env bash
# Regenerates docs/results.md's "VoS next to volume rendering" section (issue #10): for six
# shared scans, VoS models of the default (profile) sampling and of the paper's sampling,
# scored by `vos evaluate` against the DVR reference (the true view ray from its first surface
# hit, integrated like `vos dvr` until it leaves the surface), and the pictures:
#   docs/img/dvr_<scan>.png        `vos dvr` of the whole volume, the model's camera
#   docs/img/dvrref_<scan>.png     the DVR reference inside the surface (what VoS converges to)
#   docs/img/vos_<scan>.png        VoS 8×8, profile sampling (the default), vos render's defaults
#                                  (blend selection, smooth faces)
#   docs/img/vospaper_<scan>.png   VoS 8×8, paper sampling, the same rendering
#   out/fidelity/<scan>.json       vos evaluate --json (every configuration and mode)
#   out/fidelity/tables.md         the tables, formatted from the JSON (python3)
# The prose of docs/results.md is written by hand from tables.md.
#
# Usage: scripts/fidelity_results.sh [--quick]
#   BUILD=build, DATA=../shared/data, OUT=out/fidelity, VIEWS=36, SIZE=512x512,
#   CONFIGS=1x8,3x8,8x8 (cones×lines, each precomputed in both modes)
#   --quick: 4 views, 256×256, CONFIGS=8x8 (a smoke run, numbers not for the document)
# Needs the shared scans, ImageMagick (the figures over black) and a headless OpenGL 4.5
# context (EGL; llvmpipe is fine).
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD=${BUILD:-build}
DATA=${DATA:-../shared/data}
OUT=${OUT:-out/fidelity}
VIEWS=${VIEWS:-36}
SIZE=${SIZE:-512x512}
CONFIGS=${CONFIGS:-1x8,3x8,8x8}
FIG=256x256
IMG=docs/img
if [[ "${1:-}" == "--quick" ]]; then VIEWS=4; SIZE=256x256; CONFIGS=8x8; IMG="$OUT/img"; fi
VOS="$BUILD/vos"
[[ -x "$VOS" ]] || { echo "fidelity_results: $VOS not found (build first: ninja -C $BUILD)" >&2; exit 1; }
[[ -d "$DATA" ]] || { echo "fidelity_results: shared data folder $DATA not found" >&2; exit 1; }
command -v convert > /dev/null || { echo "fidelity_results: ImageMagick's convert not found (apt install imagemagick)" >&2; exit 1; }
mkdir -p "$OUT/models" "$OUT/save" "$IMG"

# The scans (name | file | read flags | iso | TF | precompute flags): scripts/fidelity_scans.sh.
# shellcheck source=scripts/fidelity_scans.sh
source scripts/fidelity_scans.sh
SCANS=("${FIDELITY_SCANS[@]}")

for row in "${SCANS[@]}"; do
  IFS='|' read -r name file read iso tf extra <<< "$row"
  src="$DATA/$file"
  [[ -f "$src" ]] || { echo "fidelity_results: $src not found" >&2; exit 1; }
  m="$OUT/models/${name}_8x8.vos"
  echo "== $name" >&2
  # shellcheck disable=SC2086  # read and extra are flag lists
  [[ -f "$m" ]] || "$VOS" -q precompute "$src" $read --iso "$iso" --cones 8 --lines 8 $extra -o "$m"
  # shellcheck disable=SC2086
  [[ -f "${m%.vos}_paper.vos" ]] || "$VOS" -q precompute "$src" $read --iso "$iso" --cones 8 --lines 8 $extra \
    --sampling paper -o "${m%.vos}_paper.vos"
  rm -rf "$OUT/save/$name"
  "$VOS" -q evaluate "$m" --tf "$tf" --views "$VIEWS" --size "$SIZE" --select both --oracle \
    --configs "$CONFIGS" --sampling-modes profile,paper --json "$OUT/$name.json" --save "$OUT/save/$name"
  "$VOS" -q dvr "$m" --tf "$tf" --size "$FIG" -o "$IMG/dvr_$name.png"
  "$VOS" -q evaluate "$m" --tf "$tf" --views 1 --size "$FIG" --select blend --save "$OUT/save/${name}_fig" > /dev/null
  "$VOS" -q evaluate "${m%.vos}_paper.vos" --tf "$tf" --views 1 --size "$FIG" --select blend \
    --save "$OUT/save/${name}_figpaper" > /dev/null
  # The saved pictures keep their alpha; the figures show them over black, as `vos dvr` does.
  flat() { convert "$1" -background black -alpha remove -alpha off -define png:exclude-chunk=date,time "$2"; }
  flat "$OUT/save/${name}_fig/reference.png" "$IMG/dvrref_$name.png"
  flat "$OUT/save/${name}_fig/8x8_blend.png" "$IMG/vos_$name.png"
  flat "$OUT/save/${name}_figpaper/8x8_blend.png" "$IMG/vospaper_$name.png"
  stat -c '%s' "$m" > "$OUT/models/${name}_8x8.bytes"
  stat -c '%s' "${m%.vos}_paper.vos" > "$OUT/models/${name}_8x8_paper.bytes"
done

python3 - "$OUT" <<'EOF'
import json, os, sys
out = sys.argv[1]
names = ["stent", "chest", "kiwi", "tooth", "headsq", "colin27"]
print_ = []
def p(s=""): print_.append(s)
p("## VoS 8×8 against the DVR reference (mean / worst view; blend = the default selection)")
p()
p("| scan | vertices | profile, blend: PSNR dB | SSIM | profile, nearest: PSNR dB | SSIM | paper sampling, blend: PSNR dB | SSIM | profile − paper dB | oracle PSNR dB | file MiB profile / paper |")
p("|---|---|---|---|---|---|---|---|---|---|---|")
sweep = []
for n in names:
    f = os.path.join(out, n + ".json")
    if not os.path.exists(f): continue
    d = json.load(open(f))
    by = {(c["sampling"], c["cones"], c["lines"]): c for c in d["configs"]}
    pr, pa = by.get(("profile", 8, 8)), by.get(("paper", 8, 8))
    def mib(suffix):
        b = os.path.join(out, "models", n + "_8x8" + suffix + ".bytes")
        return int(open(b).read()) / 2**20 if os.path.exists(b) else float("nan")
    orc = d.get("oracle", {}).get("mean_psnr", float("nan"))
    def ps(c, sel): return f"{c[sel]['mean_psnr']:.2f} / {c[sel]['worst_psnr']:.2f} | {c[sel]['mean_ssim']:.3f} / {c[sel]['worst_ssim']:.3f}"
    p(f"| {n} | {d['vertices']} | {ps(pr, 'blend')} | {ps(pr, 'nearest')} | {ps(pa, 'blend')} | "
      f"{pr['blend']['mean_psnr'] - pa['blend']['mean_psnr']:+.2f} | {orc:.2f} | {mib(''):.1f} / {mib('_paper'):.1f} |")
    for c in d["configs"]:
        sweep.append((n, c))
p()
p("## Cones × lines and store size (mean over the views)")
p()
p("| scan | sampling | cones×lines | blend PSNR dB | blend SSIM | nearest PSNR dB | nearest SSIM | store MiB | bytes/ray | bytes/sample | recompose ms |")
p("|---|---|---|---|---|---|---|---|---|---|---|")
for n, c in sweep:
    p(f"| {n} | {c['sampling']} | {c['cones']}×{c['lines']} | {c['blend']['mean_psnr']:.2f} | {c['blend']['mean_ssim']:.3f} | "
      f"{c['nearest']['mean_psnr']:.2f} | {c['nearest']['mean_ssim']:.3f} | {c['mib']:.1f} | {c['bytes_per_ray']:.2f} | "
      f"{c['bytes_per_sample']:.2f} | {c.get('compose_ms', float('nan')):.0f} |")
open(os.path.join(out, "tables.md"), "w").write("\n".join(print_) + "\n")
print("\n".join(print_))
EOF
