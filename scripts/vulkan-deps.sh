#!/usr/bin/env bash
# Makes sure the Vulkan loader, Mesa lavapipe (a CPU Vulkan driver) and the Khronos validation
# layers are installed. Installs them with apt-get when they are missing and it can; otherwise
# prints the exact command and fails.
set -euo pipefail

packages=(libvulkan1 mesa-vulkan-drivers vulkan-validationlayers)
missing=()
have_file() { compgen -G "$1" >/dev/null; }

ldconfig -p 2>/dev/null | grep -q 'libvulkan\.so\.1' || missing+=(libvulkan1)
have_file '/usr/share/vulkan/icd.d/lvp_icd*.json' || missing+=(mesa-vulkan-drivers)
have_file '/usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json' || missing+=(vulkan-validationlayers)

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "Vulkan packages missing: ${missing[*]}"
if command -v apt-get >/dev/null 2>&1; then
  if [ "$(id -u)" -eq 0 ]; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq "${packages[@]}"
    exit 0
  elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then
    sudo DEBIAN_FRONTEND=noninteractive apt-get update -qq
    sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${packages[@]}"
    exit 0
  fi
  echo "Install them with:"
  echo "  sudo apt-get install ${packages[*]}"
else
  echo "Install the Vulkan loader, Mesa's lavapipe driver and the Khronos validation layers"
  echo "with your system's package manager (Debian/Ubuntu: apt-get install ${packages[*]})."
fi
exit 1
