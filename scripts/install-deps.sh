#!/usr/bin/env bash
# Installs what cablessail needs to build, test and benchmark, from Debian's archive only.
# Idempotent: installs only the packages that are missing. Run as root on Debian 12.
set -euo pipefail
packages=(build-essential cmake pkg-config git curl python3
          libeigen3-dev libcpp-httplib-dev nlohmann-json3-dev libsqlite3-dev sqlite3
          libgtest-dev libgmock-dev libbenchmark-dev wrk
          nginx clang)  # nginx: deploy/nginx and its probe test; clang: the libFuzzer target
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
