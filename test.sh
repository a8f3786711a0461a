#!/usr/bin/env bash
# Install what is missing (as root), build with warnings as errors, run every test suite (ctest).
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
jetsim_install_packages
jetsim_install_web web tests/web
jetsim_build -DJETSIM_WERROR=ON
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
