#!/usr/bin/env bash
# Makes sure the Vulkan loader, Mesa lavapipe (a CPU Vulkan driver), the Khronos validation
# layers and, for the viewer's tests, a virtual X display (Xvfb) are installed; with
# --with-ffmpeg, ffmpeg too (`crowd render --video` and its test). Installs them
# with apt-get when they are missing and it can; otherwise prints the exact command and fails.
set -euo pipefail

packages=(libvulkan1 mesa-vulkan-drivers vulkan-validationlayers xvfb xauth
  libx11-6 libxcursor1 libxi6 libxrandr2 libxkbcommon-x11-0)
missing=()
have_file() { compgen -G "$1" >/dev/null; }

ldconfig -p 2>/dev/null | grep -q 'libvulkan\.so\.1' || missing+=(libvulkan1)
have_file '/usr/share/vulkan/icd.d/lvp_icd*.json' || missing+=(mesa-vulkan-drivers)
have_file '/usr/share/vulkan/explicit_layer.d/VkLayer_khronos_validation.json' || missing+=(vulkan-validationlayers)
command -v xvfb-run >/dev/null 2>&1 || missing+=(xvfb)
command -v xauth >/dev/null 2>&1 || missing+=(xauth)
if [ "${1:-}" = --with-ffmpeg ]; then
  packages+=(ffmpeg)
  command -v ffmpeg >/dev/null 2>&1 || missing+=(ffmpeg)
fi
# The window system libraries the viewer loads at run time.
for lib in libX11.so.6:libx11-6 libXcursor.so.1:libxcursor1 libXi.so.6:libxi6 \
           libXrandr.so.2:libxrandr2 libxkbcommon-x11.so.0:libxkbcommon-x11-0; do
  ldconfig -p 2>/dev/null | grep -q "${lib%%:*}" || missing+=("${lib##*:}")
done

if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "Packages missing: ${missing[*]}"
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
