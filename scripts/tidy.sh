#!/usr/bin/env bash
# clang-tidy (Debian's clang-tidy, .clang-tidy at the root) on the given C++ files, or, without
# arguments, on the .cpp files changed against main (committed or not). Uses the compile
# database of build/ (scripts/setup.sh makes it). Exit 1 when any warning is reported.
# A file takes 20-60 s; the whole tree about an hour on 2 cores (docs/dependencies.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
if (($# > 0)); then
  files=("$@")
else
  mapfile -t files < <( { git diff --name-only main -- '*.cpp'; git diff --name-only -- '*.cpp'; } |
                        sort -u | while read -r f; do [ -f "$f" ] && echo "$f"; done)
fi
((${#files[@]})) || { echo "tidy: no changed .cpp files" >&2; exit 0; }
log="$(mktemp)"
trap 'rm -f "$log"' EXIT
status=0
for f in "${files[@]}"; do
  clang-tidy -p build --quiet "$f" >>"$log" 2>/dev/null || status=1
done
grep -E "warning:|error:" "$log" | sort -u || true
count="$(grep -cE "warning:|error:" "$log" || true)"
echo "tidy: ${#files[@]} files, $count warnings" >&2
((count == 0 && status == 0))
