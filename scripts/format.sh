#!/usr/bin/env bash
# Formats our C++ with .clang-format (clang-format 14, Debian's). --check: change nothing, list
# the files that differ and exit 1 if any does (CI runs this).
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-fix}
files=$(git ls-files '*.cpp' '*.h')
if [[ "$mode" == "--check" ]]; then
  bad=0
  for f in $files; do
    if ! clang-format --style=file "$f" | cmp -s - "$f"; then
      echo "format: $f differs from .clang-format (run scripts/format.sh)"
      bad=1
    fi
  done
  exit $bad
fi
clang-format --style=file -i $files
