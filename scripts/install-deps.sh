#!/usr/bin/env bash
# Install emgyro's build and test dependencies from Debian's packages
# (Debian 12). Installs only what is missing; needs root (or sudo).
set -euo pipefail
packages=(build-essential cmake pkg-config libode-dev libccd-dev libbullet-dev
          libcmocka-dev libcjson-dev gnuplot-nox jq
          clang libclang-rt-14-dev clang-format clang-tidy valgrind libmujoco-dev
          libmujoco-samples)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all dependencies present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
