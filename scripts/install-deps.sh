#!/usr/bin/env bash
# The one place that lists ironkit's Debian 12 packages. Both README set-up commands and
# .ci/run call it. Run as root on a fresh Debian 12 machine; idempotent.
set -euo pipefail
PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libpcl-dev libvtk9-dev libeigen3-dev libflann-dev
  libopencv-dev libopencv-contrib-dev
  libopenimageio-dev openimageio-tools
  libpng-dev libtiff-dev   # PNG read with our own error handlers (src/io/png_read.cc); PNG/TIFF written without OpenImageIO (src/io/image_write_light.h)
  libosmesa6-dev libglew-dev
  liborocos-kdl-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libcli11-dev
  slurm-wlm munge   # the slurm ctest: a throw-away one-node cluster (eval --slurm)
  chromium nodejs
  pybind11-dev python3-dev python3-numpy python3-pytest   # import ironkit (src/python), pytest
)
# The browser test (tests/browser) drives chromium with puppeteer-core from npm. A node that
# ships its own npm (as on the build machines) needs no Debian npm, which would conflict with it.
command -v npm > /dev/null 2>&1 || PACKAGES+=(npm)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# puppeteer-core for the browser test, pinned by tests/browser/package-lock.json (no browser
# download: it drives the Debian chromium above).
browser_dir="$(cd "$(dirname "$0")/.." && pwd)/tests/browser"
if [ ! -d "$browser_dir/node_modules/puppeteer-core" ] ||
   [ "$browser_dir/package-lock.json" -nt "$browser_dir/node_modules/.package-lock.json" ]; then
  (cd "$browser_dir" && npm ci --no-audit --no-fund --loglevel=error)
fi
