#!/usr/bin/env bash
# clang-tidy (Debian's clang-tidy, LLVM 14) with the repository's .clang-tidy.
#
#   scripts/tidy.sh                 # every translation unit of the shipped code in the build's
#                                   # compile database: src/, apps/, python/ (84 + 1 + 1 files)
#   scripts/tidy.sh --all           # also tests/ and bench/ (74 more files, about as much CPU)
#   scripts/tidy.sh FILE.cpp...     # only these
#   scripts/tidy.sh --changed       # the .cpp files changed against main (committed or not)
#
# Headers under include/targetkit and the private headers of src/ and tests/ are checked through
# the translation units that include them (HeaderFilterRegex in .clang-tidy). Uses
# $TIDY_BUILD_DIR/compile_commands.json (default build/; configured when absent). Runs
# $TIDY_JOBS (default 2) clang-tidy processes at nice 10. Prints every warning once and exits 1
# when there is any (warnings are errors), 0 when the files are clean. The shipped code takes
# 28 CPU-minutes under load, --all 34 CPU-minutes on an idle machine (docs/dependencies.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
build="${TIDY_BUILD_DIR:-build}"
jobs="${TIDY_JOBS:-2}"
command -v clang-tidy >/dev/null || { echo "tidy: clang-tidy not found (apt-get install clang-tidy)" >&2; exit 2; }
if [ ! -f "$build/compile_commands.json" ]; then
  echo "tidy: configuring $build for its compile database" >&2
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
fi

if (($# == 1)) && [ "$1" = "--changed" ]; then
  mapfile -t files < <( { git diff --name-only main -- '*.cpp'; git diff --name-only -- '*.cpp'; } |
                        sort -u | while read -r f; do [ -f "$f" ] && echo "$f"; done)
elif (($# > 1)) || { (($# == 1)) && [ "$1" != "--all" ]; }; then
  files=("$@")
else
  # The project's own translation units, in the order of the compile database.
  dirs="src apps python"
  (($# == 1)) && dirs="$dirs tests bench"
  mapfile -t files < <(python3 - "$build/compile_commands.json" "$root" "$dirs" <<'EOF'
import json, os, sys
root, dirs = sys.argv[2], sys.argv[3].split()
seen = []
for entry in json.load(open(sys.argv[1])):
    rel = os.path.relpath(os.path.join(entry["directory"], entry["file"]), root)
    if rel.split(os.sep)[0] in dirs and rel not in seen:
        seen.append(rel)
print("\n".join(seen))
EOF
  )
fi
((${#files[@]})) || { echo "tidy: no files to check" >&2; exit 0; }

# One log per file (kept in $TIDY_LOG_DIR when set, with each file's "wall user system"
# seconds in a .time file beside it); clang-tidy's own exit status is not used (it is non-zero
# for a warning and for a file that does not compile alike): the logs are parsed.
if [ -n "${TIDY_LOG_DIR:-}" ]; then
  logs="$TIDY_LOG_DIR"
  mkdir -p "$logs"
else
  logs="$(mktemp -d)"
  trap 'rm -rf "$logs"' EXIT
fi
export logs build
printf '%s\0' "${files[@]}" |
  xargs -0 -n 1 -P "$jobs" bash -c \
    'out="$logs/$(echo "$1" | tr / _)"; TIMEFORMAT="%R %U %S"
     { time nice -n 10 clang-tidy -p "$build" --quiet "$1" >"$out.log" 2>&1; } 2>"$out.time" || true' bash
logs_of_run=()
for f in "${files[@]}"; do logs_of_run+=("$logs/$(echo "$f" | tr / _).log"); done
# A diagnostic line with its source excerpt and caret, once each (a header's warning is
# reported by every file that includes it).
awk '/^[^ ].*:[0-9]+:[0-9]+: (warning|error): /{show = !seen[$0]++} show && !/^[0-9]+ (warning|error)s? (generated|treated)/ && !/^Suppressed|^Use -header-filter|^Error while processing/' \
  "${logs_of_run[@]}"
count="$(cat "${logs_of_run[@]}" | { grep -E '^[^ ].*:[0-9]+:[0-9]+: (warning|error): ' || true; } | sort -u | wc -l)"
failed="$( { grep -l '^Error while processing' "${logs_of_run[@]}" || true; } | wc -l)"
if ((failed > 0)); then
  echo "tidy: ${#files[@]} files, $count warnings, $failed files not processed" >&2
else
  echo "tidy: ${#files[@]} files, $count warnings" >&2
fi
((count == 0 && failed == 0))
