#!/usr/bin/env bash
# Installs the Debian packages procsdf builds, runs and tests with, when any is missing.
# Safe to run again: it does nothing when everything is present. Needs root (or sudo) to install.
set -euo pipefail

packages=(
  build-essential cmake pkg-config
  libvulkan-dev mesa-vulkan-drivers
  glslang-dev glslang-tools
  spirv-cross libspirv-cross-c-shared-dev spirv-tools
  libglfw3-dev libglm-dev nlohmann-json3-dev libstb-dev doctest-dev
  vulkan-tools vulkan-validationlayers
  xvfb imagemagick x11-utils xdotool
  clang libclang-rt-14-dev
  python3-jsonschema python3-yaml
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

echo "setup: installing ${missing[*]}" >&2
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
