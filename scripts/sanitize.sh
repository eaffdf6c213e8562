#!/usr/bin/env bash
# The test suite built with AddressSanitizer and UndefinedBehaviorSanitizer (any report fails
# its test): a Debug build at -O1 in build-sanitize/, without the benchmarks and the Python
# module (a sanitized extension would need the runtime preloaded into python3). Run after
# scripts/setup.sh (the packages). Not yet part of the README's test command: see
# docs/dependencies.md "Development tools" for its status.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build-sanitize"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-g -O1" \
  -DTARGETKIT_SANITIZE=ON -DTARGETKIT_BUILD_BENCH=OFF -DTARGETKIT_BUILD_PYTHON=OFF >/dev/null
cmake --build "$build" -j"$(nproc)"
# Leak reports from OpenMPI's own start-up allocations are suppressed (scripts/lsan.supp);
# everything else is fatal.
export ASAN_OPTIONS="abort_on_error=0:detect_leaks=1:strict_string_checks=1"
export LSAN_OPTIONS="suppressions=$root/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" "$@"
