#!/usr/bin/env bash
# Installs what cablessail needs, from Debian's archive only. Idempotent: installs only the
# packages that are missing. Run as root on Debian 12.
#   install-deps.sh           everything: build, test, benchmark, contract checks, chromium
#   install-deps.sh --serve   only what building and serving need (scripts/serve.sh), with
#                             Node.js + npm for building the dashboard
set -euo pipefail
packages=(build-essential cmake ninja-build pkg-config curl jq  # jq: the docs' commands
          libeigen3-dev libcpp-httplib-dev libssl-dev openssl nlohmann-json3-dev libsqlite3-dev
          libnlopt-cxx-dev libboost-dev)  # design_search: NLopt's COBYLA, Boost.Math
# The dashboard (web/, built by serve.sh too) and the contract checks (tools/contract) run on
# Node.js with npm; a machine that already has both (from any source) keeps them, as Debian's
# npm would conflict with a bundled one.
command -v node >/dev/null 2>&1 || packages+=(nodejs)
command -v npm >/dev/null 2>&1 || packages+=(npm)
if [ "${1:-}" != "--serve" ]; then
  packages+=(git python3 sqlite3 libgtest-dev libgmock-dev libbenchmark-dev wrk
             prometheus  # for promtool (tests/contract/test_metrics.py)
             nginx  # deploy/nginx and its probe test
             clang libclang-rt-14-dev  # the libFuzzer target (the runtimes are only a Recommends)
             procps  # ps, for deploy/slurm and the Slurm node-loss test
             chromium     # headless, for the dashboard's browser tests (web/tests/browser)
             slurm-wlm munge)  # the Slurm executor's tests (deploy/slurm/up.sh starts them)
fi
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
