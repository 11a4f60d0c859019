#!/usr/bin/env bash
# Builds and runs the test suite.
set -euo pipefail
cd "$(dirname "$0")/.."
# Only what the suite runs (the validation, label `validation`, and the benchmarks are built by
# scripts/build.sh and validation/run.sh): BUILD_TARGETS overrides.
BUILD_TARGETS="${BUILD_TARGETS:-stallflutter stallflutter_tests}" scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)" -LE validation
