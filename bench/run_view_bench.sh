#!/usr/bin/env bash
# The viewer's numbers (issue 11) on the shared stent: builds the two models the issue names
# (~84k vertices and the full 295k-vertex surface, 8 cones x 8 lines) with `vos precompute`,
# then runs bench_view under Xvfb at 1280x800 on each, the 84k one also with the background
# precompute of the scan. Prints `uptime` before and after: the machine is shared.
#   bench/run_view_bench.sh [BUILD_DIR] [OUT_DIR]     (default build, /tmp/vos-view-bench)
set -euo pipefail
build=${1:-build}
out=${2:-/tmp/vos-view-bench}
data=${VOS_SHARED_DATA:-$(cd "$(dirname "$0")/../.." && pwd)/shared/data}
scan=$data/stent_128x128x256_uint8.raw.gz
mkdir -p "$out"
[[ -f $out/stent84k.vos ]] || "$build/vos" --quiet precompute "$scan" --iso 16.5 --cones 8 --lines 8 \
  --target-vertices 84000 -o "$out/stent84k.vos" > /dev/null
[[ -f $out/stentfull.vos ]] || "$build/vos" --quiet precompute "$scan" --iso 16.5 --cones 8 --lines 8 \
  -o "$out/stentfull.vos" > /dev/null
xvfb=(xvfb-run -a -s "-screen 0 1600x1200x24 -noreset")
echo "uptime: $(uptime)"
"${xvfb[@]}" "$build/bench/bench_view" "$out/stent84k.vos" --size 1280x800 --runs 5 \
  --scan "$scan" --iso 16.5 --cones 8 --lines 8 --target-vertices 84000
echo "uptime: $(uptime)"
"${xvfb[@]}" "$build/bench/bench_view" "$out/stentfull.vos" --size 1280x800 --runs 5
echo "uptime: $(uptime)"
