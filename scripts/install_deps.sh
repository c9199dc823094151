#!/usr/bin/env bash
# Installs the Debian packages that the build, the tests and the demo need, only when one is missing.
# Why each one is here: README.md, section "Dependencies".
set -euo pipefail
PACKAGES=(
  build-essential cmake ccache pkg-config
  libtorch-dev libopenblas0-pthread libopenblas0-openmp libgloo-dev libdnnl-dev
  libopencv-dev libpng-dev libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev python3-torch
  espeak-ng libespeak-ng-dev sox
  libpocketsphinx-dev libsphinxbase-dev pocketsphinx-en-us alsa-utils
  sphinxtrain pocketsphinx sphinxbase-utils
  libcpp-httplib-dev chromium
  libonnx-dev libprotobuf-dev
)
missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
