# Shared set-up for ./run.sh and ./test.sh (sourced, not executed): install the Debian packages the
# build needs (as root), configure into build/ once, and build incrementally; install the dashboard's npm
# packages (web/: uPlot; tests/web/: playwright-core for the browser tests) from their lock files.
# Usage: jetsim_install_packages; jetsim_install_web [DIR...]; jetsim_build [extra cmake -D options...]

JETSIM_PACKAGES=(
  cmake g++ pkg-config
  clang libclang-rt-14-dev
  libeigen3-dev libbullet-dev libmujoco-dev libmujoco-samples libqhull-dev liburdfdom-dev nlohmann-json3-dev coinor-libipopt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libboost-dev
  libosmesa6-dev libpng-dev libjpeg-dev ffmpeg libavcodec-dev libavformat-dev libavutil-dev libswscale-dev
  nodejs npm chromium fonts-liberation
  gnuplot-nox
  python3 python3-yaml
)

jetsim_missing_packages() {
  local missing=() p provided
  # a package also counts as there when an installed one provides it (e.g. a Node.js build that bundles
  # npm and conflicts with Debian's npm package)
  provided=" $(dpkg-query -W -f='${Status}|${Provides}\n' 2>/dev/null | sed -n 's/^install ok installed|//p' |
    sed -e 's/([^)]*)//g' -e 's/:any//g' -e 's/,/ /g' | tr -s ' \n' '  ') "
  for p in "${JETSIM_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" && continue
    [[ "$provided" == *" $p "* ]] && continue
    missing+=("$p")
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

# npm packages from the lock files (npm ci) in the given directories (default: web tests/web, relative to
# the project root). A directory whose node_modules already matches its package-lock.json is skipped, so
# this works offline once installed.
jetsim_install_web() {
  local root dir dirs=("$@")
  root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
  [ ${#dirs[@]} -eq 0 ] && dirs=(web tests/web)
  if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    echo "jetsim: node and npm are needed for the dashboard's packages (${dirs[*]}): install the Debian" \
      "packages nodejs and npm (jetsim_install_packages does it as root)" >&2
    return 1
  fi
  for dir in "${dirs[@]}"; do
    dir="$root/$dir"
    [ -f "$dir/package-lock.json" ] || continue
    # npm keeps what it installed in node_modules/.package-lock.json: compare every locked package
    if node -e '
      const fs = require("fs"), path = require("path"), dir = process.argv[1];
      const want = JSON.parse(fs.readFileSync(path.join(dir, "package-lock.json"), "utf8")).packages || {};
      const have = JSON.parse(fs.readFileSync(path.join(dir, "node_modules/.package-lock.json"), "utf8")).packages || {};
      const ok = Object.entries(want).every(([k, v]) => k === "" || (have[k] && have[k].version === v.version &&
        fs.existsSync(path.join(dir, k, "package.json"))));
      process.exit(ok ? 0 : 1);' "$dir" 2>/dev/null; then
      continue
    fi
    echo "jetsim: installing npm packages in ${dir#"$root"/}/ (npm ci)"
    if ! (cd "$dir" && npm ci --prefer-offline --no-audit --no-fund); then
      echo "jetsim: npm ci failed in $dir (is the npm registry reachable?)" >&2
      return 1
    fi
  done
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
