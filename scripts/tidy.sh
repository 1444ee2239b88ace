#!/usr/bin/env bash
# Runs clang-tidy (.clang-tidy) over our sources using build/compile_commands.json. Exit 1 on
# any warning in our code. Usage: scripts/tidy.sh [files...] (default: every .cpp we own).
set -euo pipefail
cd "$(dirname "$0")/.."
db=${VOS_TIDY_BUILD:-build}
[[ -f "$db/compile_commands.json" ]] || { echo "tidy: $db/compile_commands.json missing (configure first)"; exit 2; }
files=("$@")
if ((${#files[@]} == 0)); then mapfile -t files < <(git ls-files 'src/*.cpp' 'cmd/*.cpp'); fi
out=$(clang-tidy -p "$db" --quiet "${files[@]}" 2>/dev/null | grep -E '^/.*(warning|error):' || true)
if [[ -n "$out" ]]; then echo "$out"; echo "tidy: $(echo "$out" | wc -l) finding(s)"; exit 1; fi
echo "tidy: clean (${#files[@]} files)"
