#!/usr/bin/env bash
# Main job: install what is missing (as root), build if needed, then run the default scenario.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh
jetsim_install_packages
jetsim_build
robot=scenarios/robots/jet-humanoid
exec ./build/jetsim model "$robot/model.urdf" --jets "$robot/jets.json" --controlled "$robot/joints.json" \
  --posture "$robot/initial_posture.json" "$@"
