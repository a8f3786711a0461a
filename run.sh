#!/usr/bin/env bash
# Main job: install what is missing (as root), build if needed, then start the simulation service with the
# default robot hovering until stopped (scenarios/hover-until-stopped.json) on http://127.0.0.1:8080/ (loopback only, real time).
# Extra arguments go to `jetsim serve` (e.g. --scenario scenarios/paper-right-arm-fault.json --speed 2).
# Stop with Ctrl-C: the run's log.csv and summary.json are finished under out/runs/.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
jetsim_install_packages
jetsim_install_web web || echo "jetsim: without uPlot (web/node_modules) the dashboard has no plots" >&2
jetsim_build
echo "jetsim: dashboard at http://127.0.0.1:8080/  (API: http://127.0.0.1:8080/api/openapi.json)"
exec ./build/jetsim serve --port 8080 "$@"
