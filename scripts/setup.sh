# Shared set-up for ./run.sh and ./test.sh (sourced, not executed): install the Debian packages the
# build needs (as root), configure into build/ once, and build incrementally.
# Usage: jetsim_setup [extra cmake -D options...]

JETSIM_PACKAGES=(
  cmake g++ pkg-config
  libeigen3-dev libbullet-dev liburdfdom-dev nlohmann-json3-dev coinor-libipopt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libboost-dev
  libosmesa6-dev libpng-dev libjpeg-dev ffmpeg libavcodec-dev libavformat-dev libavutil-dev libswscale-dev
)

jetsim_missing_packages() {
  local missing=() p
  for p in "${JETSIM_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  echo "${missing[@]}"
}

jetsim_install_packages() {
  local missing
  missing=$(jetsim_missing_packages)
  [ -z "$missing" ] && return 0
  if [ "$(id -u)" -eq 0 ]; then
    echo "jetsim: installing Debian packages: $missing"
    apt-get update -qq
    # shellcheck disable=SC2086
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $missing
  else
    echo "jetsim: missing Debian packages. Install them with:" >&2
    echo "  sudo apt-get install -y --no-install-recommends $missing" >&2
    return 1
  fi
}

jetsim_build() {
  local root build_dir
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
  build_dir="$root/build"
  if [ ! -f "$build_dir/CMakeCache.txt" ]; then
    cmake -S "$root" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "$@"
  elif [ $# -gt 0 ]; then
    # re-apply options only when they differ from the cache (a no-op otherwise)
    local opt name value
    for opt in "$@"; do
      name=${opt#-D}; name=${name%%=*}; value=${opt#*=}
      if ! grep -q "^${name}:[A-Z]*=${value}\$" "$build_dir/CMakeCache.txt"; then
        cmake -S "$root" -B "$build_dir" "$@"
        break
      fi
    done
  fi
  cmake --build "$build_dir" -j "$(nproc)"
}
