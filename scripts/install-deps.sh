#!/usr/bin/env bash
# Installs weave's build and test dependencies from Debian 12 packages.
# Quick when everything is present already: it only calls apt-get when a package is missing.
set -euo pipefail

packages=(
  cmake ninja-build g++ pkg-config
  libeigen3-dev libfcl-dev libccd-dev libompl-dev libboost-dev libboost-filesystem-dev
  libnlopt-cxx-dev coinor-libipopt-dev libcgal-dev libgmp-dev libmpfr-dev
  liburdfdom-dev liburdfdom-headers-dev libconsole-bridge-dev libz3-dev z3 libyaml-cpp-dev nlohmann-json3-dev
  libcli11-dev libgtest-dev libgmock-dev libassimp-dev cvc5 libtinyxml2-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
