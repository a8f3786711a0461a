#!/usr/bin/env bash
# Main job: install what is missing (as root), build if needed, then fly the default scenario (the paper's
# right-arm turbine loss) headless; results in out/ (log.csv, summary.json). Extra arguments go to `jetsim run`.
# The browser dashboard at http://127.0.0.1:8080 comes with the server (not built yet).
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
jetsim_install_packages
jetsim_build
robot=scenarios/robots/jet-humanoid
./build/jetsim model "$robot/model.urdf" --jets "$robot/jets.json" --controlled "$robot/joints.json" \
  --posture "$robot/initial_posture.json" | head -n 4
exec ./build/jetsim run scenarios/paper-right-arm-fault.json --out out "$@"
