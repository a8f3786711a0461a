#!/usr/bin/env bash
# Install what is missing (as root), build with warnings as errors, run every test suite (ctest), then run each
# fuzz target for 30 s (scripts/fuzz.sh, docs/fuzzing.md; JETSIM_FUZZ_SECONDS=N changes it, 0 skips it).
# Arguments go to ctest; with arguments (one suite, say) the fuzz targets are not run.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
jetsim_install_packages
jetsim_install_web web tests/web
jetsim_build -DJETSIM_WERROR=ON
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
if [ $# -eq 0 ] && [ "${JETSIM_FUZZ_SECONDS:-30}" != 0 ]; then
  scripts/fuzz.sh
fi
