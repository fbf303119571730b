#!/usr/bin/env bash
# Installs the Debian packages that the build, the tests and the reports need.
# Idempotent and quiet when everything is present; runs as root (or via sudo) on Debian 12.
#
# To add a dependency, add a line to PACKAGES: "<debian-package>" or
# "<debian-package>:<command>", the second form counting the package as present when
# <command> is on PATH (for tools a machine may carry from elsewhere, e.g. Node.js and npm).
set -euo pipefail

PACKAGES=(
  # build
  build-essential
  cmake
  ninja-build
  ccache
  pkg-config
  git
  # libraries
  libeigen3-dev
  libyaml-cpp-dev
  libcli11-dev
  nlohmann-json3-dev
  # tests and benchmarks
  libgtest-dev
  libgmock-dev
  libbenchmark-dev
  # reports (bundling with npm) and browser tests
  nodejs:node
  npm:npm
  chromium:chromium
  fonts-liberation
)

missing=()
for entry in "${PACKAGES[@]}"; do
  pkg=${entry%%:*}
  cmd=${entry#*:}
  if [[ "$cmd" != "$entry" ]] && command -v "$cmd" >/dev/null 2>&1; then
    continue
  fi
  status=$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)
  if [[ "$status" != "install ok installed" ]]; then
    missing+=("$pkg")
  fi
done

if ((${#missing[@]} == 0)); then
  exit 0
fi

SUDO=()
if ((EUID != 0)); then
  SUDO=(sudo)
fi
echo "setup: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
# Another apt-get may be running (a package manager or a second set-up): wait for its lock.
APT_OPTS=(-o DPkg::Lock::Timeout=900 -o Acquire::Retries=3)
"${SUDO[@]}" apt-get "${APT_OPTS[@]}" update -qq
"${SUDO[@]}" apt-get "${APT_OPTS[@]}" install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "setup: done"
