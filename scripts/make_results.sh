#!/usr/bin/env bash
# Regenerates the measurements and pictures of docs/results.md:
#   docs/img/*.png            the figures (256×256, small PNGs)
#   out/results/*.json        raw numbers (vos evaluate --json, bench_dvr's JSON line)
#   out/results/tables.md     the tables of docs/results.md, formatted from the JSON (python3)
# The prose of docs/results.md is written by hand from tables.md; rerun this script and
# update the numbers there when the code changes.
#
# Usage: scripts/make_results.sh [--quick]
#   BUILD=build (folder with the vos program and bench/), VTK_BUILD=build-vtk (-DVOS_WITH_VTK=ON),
#   DATA=../shared/data,
#   OUT=out/results, VIEWS=36, EVAL_SIZE=512x512, SWEEP_SIZE=256x256
#   --quick: 8 views and 256x256 everywhere (a smoke run, numbers not for the document)
# Needs the shared scans (../shared/data) and a headless OpenGL 4.5 context (EGL, llvmpipe
# is fine). With build-vtk/bench/bench_dvr and xvfb-run present, DVR is also timed against VTK.
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD=${BUILD:-build}
VTK_BUILD=${VTK_BUILD:-build-vtk}
DATA=${DATA:-../shared/data}
OUT=${OUT:-out/results}
IMG=docs/img
VIEWS=${VIEWS:-36}
EVAL_SIZE=${EVAL_SIZE:-512x512}
SWEEP_SIZE=${SWEEP_SIZE:-256x256}
FIG=256x256
if [[ "${1:-}" == "--quick" ]]; then VIEWS=8; EVAL_SIZE=256x256; fi
VOS="$BUILD/vos"
[[ -x "$VOS" ]] || { echo "make_results: $VOS not found (build first: ninja -C $BUILD)" >&2; exit 1; }
[[ -d "$DATA" ]] || { echo "make_results: shared data folder $DATA not found" >&2; exit 1; }
mkdir -p "$OUT/tf" "$OUT/models" "$OUT/eval" "$IMG"
M="$OUT/models"
log() { echo "== $*" >&2; }

STENT="$DATA/stent_128x128x256_uint8.raw.gz"
KIWI="$DATA/kiwi_128x128x128_uint8.raw"
KIWI_SP="--spacing 0.46875,0.46875,0.5"
CHEST="$DATA/lidc2chest_256x256x133_uint8.raw.gz"
CHEST_SP="--spacing 1.40625,1.40625,2.5"

# --- transfer functions (ParaView preset format + vos fields) ------------------------------
cat > "$OUT/tf/stent.json" <<'EOF'
[{"Name": "stent", "ColorSpace": "RGB",
  "RGBPoints": [0, 0.25, 0.05, 0.05,  30, 0.75, 0.15, 0.12,  70, 0.95, 0.45, 0.35,  120, 0.95, 0.88, 0.75,  200, 0.70, 0.90, 1.00,  255, 1, 1, 1],
  "Points": [0, 0, 0.5, 0,  20, 0.0, 0.5, 0,  40, 0.08, 0.5, 0,  90, 0.25, 0.5, 0,  150, 0.6, 0.5, 0,  255, 0.95, 0.5, 0],
  "vosSurfaceColor": [0.55, 0.25, 0.22]}]
EOF
KIWI_RGB='"RGBPoints": [0, 0.10, 0.06, 0.03,  40, 0.30, 0.22, 0.08,  70, 0.45, 0.62, 0.15,  130, 0.62, 0.82, 0.25,  200, 0.90, 0.95, 0.55,  255, 1, 1, 0.8]'
cat > "$OUT/tf/kiwi.json" <<EOF
[{"Name": "kiwi", "ColorSpace": "RGB", $KIWI_RGB,
  "Points": [0, 0, 0.5, 0,  30, 0.0, 0.5, 0,  60, 0.008, 0.5, 0,  130, 0.02, 0.5, 0,  200, 0.1, 0.5, 0,  255, 0.4, 0.5, 0],
  "vosSurfaceColor": [0.45, 0.32, 0.18]}]
EOF
# Figure 7(a): opaque at both ends of the ray (outer parts and the pulp hiding the seeds).
cat > "$OUT/tf/kiwi_ends.json" <<EOF
[{"Name": "kiwi-ray-ends", "ColorSpace": "RGB", $KIWI_RGB,
  "vosOpacityMode": "position",
  "vosPositionOpacity": [0, 1, 0.15, 0.25, 0.3, 0, 0.7, 0, 0.85, 0.25, 1, 1],
  "vosSurfaceColor": [0.45, 0.32, 0.18]}]
EOF
# Figure 7(b): opaque only for t in [0.39, 0.47] and [0.53, 0.64] (the paper's values).
cat > "$OUT/tf/kiwi_hole.json" <<EOF
[{"Name": "kiwi-inner-hole", "ColorSpace": "RGB", $KIWI_RGB,
  "vosOpacityMode": "position",
  "vosPositionOpacity": [0, 0, 0.36, 0, 0.39, 1, 0.47, 1, 0.50, 0, 0.53, 1, 0.64, 1, 0.67, 0, 1, 0],
  "vosSurfaceColor": [0.45, 0.32, 0.18]}]
EOF

# --- models ---------------------------------------------------------------------------------
pre() { local out=$1; shift; [[ -f "$out" ]] || "$VOS" -q precompute "$@" -o "$out" > "${out%.vos}.txt"; }
log "models"
for c in 3x8 6x8 8x8; do
  pre "$M/stent_$c.vos" "$STENT" --iso 16.5 --cones "${c%x*}" --lines "${c#*x}"
done
pre "$M/chest_8x8.vos" "$CHEST" $CHEST_SP --iso 59.5 --cones 8 --lines 8
pre "$M/chest_8x8_84000.vos" "$CHEST" $CHEST_SP --iso 59.5 --cones 8 --lines 8 --target-vertices 84000
pre "$M/kiwi_8x8.vos" "$KIWI" $KIWI_SP --iso 40.5 --cones 8 --lines 8
pre "$M/kiwi_last_8x8.vos" "$KIWI" $KIWI_SP --iso 40.5 --cones 8 --lines 8 --ray-end last
for t in 150000 84000 40000 20000; do
  pre "$M/stent_8x8_$t.vos" "$STENT" --iso 16.5 --cones 8 --lines 8 --target-vertices $t
  pre "$M/kiwi_8x8_$t.vos" "$KIWI" $KIWI_SP --iso 40.5 --cones 8 --lines 8 --target-vertices $t
done

# The paper-era protocol: the exact VoS reference and the paper's face average (both are no
# longer the defaults: `--against dvr` since issue #10, `--face smooth` after it), unless a
# call names its own --face.
ev() {
  local face=(--face average)
  [[ " $* " == *" --face "* ]] && face=()
  "$VOS" -q evaluate --against vos "${face[@]}" "$@"
}
STENT_EV=(--volume "$STENT" --tf ct-soft-tissue)
KIWI_EV=(--volume "$KIWI" $KIWI_SP --tf mri)
# --- Table 1 and the headline targets: 3x8, 6x8, 8x8, 36 views, the built-in presets -----------
log "table 1 (stent, chest; full and ~84k vertices) and the kiwi target"
ev "$M/stent_8x8.vos" "${STENT_EV[@]}" --views $VIEWS --size $EVAL_SIZE \
   --configs 3x8,6x8,8x8 --oracle --json "$OUT/eval/table1_stent.json" > "$OUT/eval/table1_stent.txt"
ev "$M/stent_8x8_84000.vos" "${STENT_EV[@]}" --views $VIEWS --size $EVAL_SIZE \
   --configs 3x8,6x8,8x8 --json "$OUT/eval/table1_stent_84k.json" > "$OUT/eval/table1_stent_84k.txt"
ev "$M/chest_8x8.vos" --volume "$CHEST" $CHEST_SP --tf ct-soft-tissue --views $VIEWS --size $EVAL_SIZE \
   --configs 3x8,6x8,8x8 --json "$OUT/eval/table1_chest.json" > "$OUT/eval/table1_chest.txt"
ev "$M/chest_8x8_84000.vos" --volume "$CHEST" $CHEST_SP --tf ct-soft-tissue --views $VIEWS --size $EVAL_SIZE \
   --configs 3x8,6x8,8x8 --json "$OUT/eval/table1_chest_84k.json" > "$OUT/eval/table1_chest_84k.txt"
ev "$M/kiwi_8x8.vos" "${KIWI_EV[@]}" --views $VIEWS --size $EVAL_SIZE \
   --configs 3x8,6x8,8x8 --oracle --json "$OUT/eval/target_kiwi.json" > "$OUT/eval/target_kiwi.txt"

# --- quality against cones x lines (smaller images, more configurations) --------------------------
log "quality sweep"
SWEEP=1x8,2x8,3x8,4x8,6x8,8x8,8x16,16x16
ev "$M/stent_8x8.vos" "${STENT_EV[@]}" --views $VIEWS --size $SWEEP_SIZE \
   --configs $SWEEP --oracle --json "$OUT/eval/sweep_stent.json" --save "$OUT/eval/sweep_stent" > "$OUT/eval/sweep_stent.txt"
ev "$M/kiwi_8x8.vos" "${KIWI_EV[@]}" --views $VIEWS --size $SWEEP_SIZE \
   --configs $SWEEP --oracle --json "$OUT/eval/sweep_kiwi.json" > "$OUT/eval/sweep_kiwi.txt"
# Face colouring (smooth instead of the paper's face average) and the figures' transfer functions.
ev "$M/stent_8x8.vos" "${STENT_EV[@]}" --views $VIEWS --size $SWEEP_SIZE \
   --face smooth --configs 8x8 --oracle --json "$OUT/eval/smooth_stent.json" > "$OUT/eval/smooth_stent.txt"
ev "$M/kiwi_8x8.vos" "${KIWI_EV[@]}" --views $VIEWS --size $SWEEP_SIZE \
   --face smooth --configs 8x8 --oracle --json "$OUT/eval/smooth_kiwi.json" > "$OUT/eval/smooth_kiwi.txt"
ev "$M/stent_8x8.vos" --volume "$STENT" --tf "$OUT/tf/stent.json" --views $VIEWS --size $SWEEP_SIZE \
   --configs 8x8 --oracle --json "$OUT/eval/figtf_stent.json" > "$OUT/eval/figtf_stent.txt"
ev "$M/kiwi_8x8.vos" --volume "$KIWI" $KIWI_SP --tf "$OUT/tf/kiwi.json" --views $VIEWS --size $SWEEP_SIZE \
   --configs 8x8 --oracle --json "$OUT/eval/figtf_kiwi.json" > "$OUT/eval/figtf_kiwi.txt"

# --- mesh simplification: quality against the full-resolution reference, and speed ----------------
log "simplification"
for name in stent kiwi; do
  if [[ $name == stent ]]; then args=("${STENT_EV[@]}"); else args=("${KIWI_EV[@]}"); fi
  for t in full 150000 84000 40000 20000; do
    model="$M/${name}_8x8_$t.vos"; [[ $t == full ]] && model="$M/${name}_8x8.vos"
    ev "$model" "${args[@]}" --views $VIEWS --size $SWEEP_SIZE --configs 8x8 \
       --reference-surface full --json "$OUT/eval/simplify_${name}_$t.json" > "$OUT/eval/simplify_${name}_$t.txt"
  done
done

# --- figures ----------------------------------------------------------------------------------
log "figures"
R="$VOS -q render --face average"  # the paper's face colouring (the default is smooth)
# Figure 4: conventional DVR vs shaded surface (stent, same camera).
"$VOS" -q dvr "$STENT" --tf "$OUT/tf/stent.json" --frame "$M/stent_8x8.vos" --shading --size $FIG \
   --background 0,0,0,1 -o $IMG/fig4a_stent_dvr.png > /dev/null
$R "$M/stent_8x8.vos" --mode surface --size $FIG -o $IMG/fig4b_stent_surface.png > /dev/null
# Figure 5: VoS with 3, 6, 8 cones of 8 lines, and 8x8 from a second viewpoint.
for c in 3x8 6x8 8x8; do $R "$M/stent_$c.vos" --tf "$OUT/tf/stent.json" --size $FIG -o $IMG/fig5_stent_$c.png > /dev/null; done
$R "$M/stent_8x8.vos" --tf "$OUT/tf/stent.json" --size $FIG --az 150 --el 10 -o $IMG/fig5d_stent_8x8_view2.png > /dev/null
# Figure 6: kiwi (standing in for the papaya), DVR vs VoS 8x8, two views.
for v in "30 20 a" "0 70 b"; do  # a: from the side; b: from above, across the core
  set -- $v
  "$VOS" -q dvr "$KIWI" $KIWI_SP --tf "$OUT/tf/kiwi.json" --frame "$M/kiwi_8x8.vos" --shading --az $1 --el $2 \
     --size $FIG --background 0,0,0,1 -o $IMG/fig6${3}_kiwi_dvr.png > /dev/null
  $R "$M/kiwi_last_8x8.vos" --tf "$OUT/tf/kiwi.json" --az $1 --el $2 --size $FIG -o $IMG/fig6${3}_kiwi_vos.png > /dev/null
done
# Figure 7: position-based opacity (last-exit rays through the whole fruit).
$R "$M/kiwi_last_8x8.vos" --tf "$OUT/tf/kiwi_ends.json" --el 70 --size $FIG -o $IMG/fig7a_kiwi_ray_ends.png > /dev/null
$R "$M/kiwi_last_8x8.vos" --tf "$OUT/tf/kiwi_hole.json" --el 70 --size $FIG -o $IMG/fig7b_kiwi_inner_hole.png > /dev/null
# Quality: exact reference, VoS nearest / blend, and the difference (stent, view 0 of the sweep).
cp "$OUT/eval/sweep_stent/reference.png" $IMG/quality_stent_reference.png
cp "$OUT/eval/sweep_stent/8x8_nearest.png" $IMG/quality_stent_8x8_nearest.png
cp "$OUT/eval/sweep_stent/8x8_blend.png" $IMG/quality_stent_8x8_blend.png
cp "$OUT/eval/sweep_stent/1x8_nearest.png" $IMG/quality_stent_1x8_nearest.png
"$VOS" compare $IMG/quality_stent_reference.png $IMG/quality_stent_8x8_nearest.png \
   --diff $IMG/quality_stent_8x8_nearest_diff.png > "$OUT/eval/quality_stent_diff.txt"

# --- DVR speed ----------------------------------------------------------------------------------
log "DVR benchmark"
if [[ -x "$VTK_BUILD/bench/bench_dvr" ]] && command -v xvfb-run > /dev/null; then
  xvfb-run -a -s "-screen 0 1024x1024x24 -noreset" "$VTK_BUILD/bench/bench_dvr" --runs 5 | tee "$OUT/bench_dvr.txt" | tail -1 > "$OUT/bench_dvr.json"
elif [[ -x "$BUILD/bench/bench_dvr" ]]; then
  "$BUILD/bench/bench_dvr" --runs 5 | tee "$OUT/bench_dvr.txt" | tail -1 > "$OUT/bench_dvr.json"
fi

# --- tables -------------------------------------------------------------------------------------
if command -v python3 > /dev/null; then
  python3 - "$OUT" > "$OUT/tables.md" <<'PY'
import json, os, sys
out = sys.argv[1]
def load(name):
    p = os.path.join(out, 'eval', name + '.json')
    return json.load(open(p)) if os.path.exists(p) else None
def f(v, d=2):
    return '—' if v is None else f'{v:.{d}f}'
print('## Table 1\n')
for name in ['table1_stent', 'table1_stent_84k', 'table1_chest', 'table1_chest_84k', 'target_kiwi']:
    j = load(name)
    if not j: continue
    print(f"### {name}: {j['vertices']} vertices, {j['triangles']} triangles, {j['width']}x{j['height']}, {j['views']} views, reference {j['reference_ms']:.0f} ms/frame\n")
    print('| config | pre-vis (s) | best case (s) | worst case (s) | VoS ms/frame (fps) | MiB | nearest PSNR mean / worst | nearest SSIM | blend PSNR mean / worst | blend SSIM |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    for r in j['configs']:
        n, b = r.get('nearest', {}), r.get('blend', {})
        print(f"| {r['cones']}x{r['lines']} | {r['previs_ms']/1000:.2f} | {r['compose_best_ms']/1000:.3f} | {r['compose_worst_ms']/1000:.3f} | "
              f"{n.get('vos_ms', 0):.0f} ({1000/max(n.get('vos_ms', 1e9), 1e-9):.1f}) | {r['mib']:.0f} | "
              f"{f(n.get('mean_psnr'))} / {f(n.get('worst_psnr'))} | {f(n.get('mean_ssim'), 3)} | "
              f"{f(b.get('mean_psnr'))} / {f(b.get('worst_psnr'))} | {f(b.get('mean_ssim'), 3)} |")
    if 'oracle' in j:
        o = j['oracle']
        print(f"| oracle (exact directions at vertices) | | | | | | {f(o['mean_psnr'])} / {f(o['worst_psnr'])} | {f(o['mean_ssim'], 3)} | | |")
    print()
print('## Quality sweep\n')
for name in ['sweep_stent', 'sweep_kiwi', 'smooth_stent', 'smooth_kiwi', 'figtf_stent', 'figtf_kiwi']:
    j = load(name)
    if not j: continue
    print(f"### {name} ({j['width']}x{j['height']}, {j['views']} views, face {j['face']}, TF {j['tf']})\n")
    print('| config | rays/vertex | MiB | nearest PSNR mean / worst | nearest SSIM | blend PSNR mean / worst | blend SSIM | blend − nearest (dB) |')
    print('|---|---|---|---|---|---|---|---|')
    for r in j['configs']:
        n, b = r['nearest'], r['blend']
        d = None if n['mean_psnr'] is None or b['mean_psnr'] is None else b['mean_psnr'] - n['mean_psnr']
        print(f"| {r['cones']}x{r['lines']} | {r['cones']*r['lines']} | {r['mib']:.0f} | {f(n['mean_psnr'])} / {f(n['worst_psnr'])} | {f(n['mean_ssim'],3)} | "
              f"{f(b['mean_psnr'])} / {f(b['worst_psnr'])} | {f(b['mean_ssim'],3)} | {f(d)} |")
    if 'oracle' in j:
        o = j['oracle']
        print(f"| oracle | ∞ | | {f(o['mean_psnr'])} / {f(o['worst_psnr'])} | {f(o['mean_ssim'],3)} | | | |")
    print()
print('## Simplification (8x8, against the full-resolution reference)\n')
for name in ['stent', 'kiwi']:
    print(f'### {name}\n')
    print('| target vertices | vertices | triangles | pre-vis (s) | MiB | VoS ms/frame | nearest PSNR | nearest SSIM | blend PSNR | blend SSIM |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    for t in ['full', '150000', '84000', '40000', '20000']:
        j = load(f'simplify_{name}_{t}')
        if not j: continue
        r = j['configs'][0]
        n, b = r['nearest'], r['blend']
        print(f"| {t} | {j['vertices']} | {j['triangles']} | {r['previs_ms']/1000:.2f} | {r['mib']:.0f} | {n['vos_ms']:.0f} | {f(n['mean_psnr'])} | {f(n['mean_ssim'],3)} | {f(b['mean_psnr'])} | {f(b['mean_ssim'],3)} |")
    print()
p = os.path.join(out, 'bench_dvr.json')
if os.path.exists(p):
    j = json.load(open(p))
    print(f"## DVR ({j['size']}x{j['size']}, {j['threads']} threads)\n")
    print('| volume | TF | ours ms/frame | VTK ms/frame | ours / VTK |')
    print('|---|---|---|---|---|')
    for v in j['volumes']:
        vt = v['vtk_ms_per_frame']
        print(f"| {v['volume']} | {v['tf']} | {v['ms_per_frame']:.1f} | {f(vt if vt > 0 else None, 1)} | {f(v['ms_per_frame']/vt if vt > 0 else None)} |")
PY
  log "tables: $OUT/tables.md"
fi
du -sh $IMG >&2
