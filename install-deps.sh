#!/usr/bin/env bash
# Installs what cgpipe needs to build, test and benchmark, on Debian bookworm.
# Idempotent: asks apt only for packages that are missing, and says what it does.
#   ./install-deps.sh            install what is missing (needs root or sudo)
#   ./install-deps.sh --check    only report what is missing; exit 1 if anything is
set -euo pipefail

packages=(
  g++ cmake make pkg-config git          # toolchain
  libglm-dev                             # math
  libopenimageio-dev                     # image I/O (textures/ only)
  libcli11-dev                           # command line
  nlohmann-json3-dev                     # scene files, reports
  libgtest-dev libgmock-dev              # tests
  libbenchmark-dev                       # benchmarks
  libosmesa6-dev                         # Mesa llvmpipe/softpipe, the peer bench/llvmpipe measures against
  chromium                               # headless browser check of the profile's HTML report (tests)
  python3                                # bench/programs/compare_profiles.py, tests' make_bad_files.py
  clang libclang-rt-14-dev               # the fuzz preset: clang with the libFuzzer, ASan and UBSan runtimes
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: missing: ${missing[*]}"
if [ "${1:-}" = "--check" ]; then exit 1; fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "install-deps: error: need root (or sudo) to install: ${missing[*]}" >&2; exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
echo "install-deps: apt-get update"
if ! $SUDO apt-get update -qq; then
  echo "install-deps: error: apt-get update failed (no network or no Debian mirror reachable?)" >&2; exit 1
fi
echo "install-deps: apt-get install ${missing[*]}"
if ! $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/tmp/cgpipe-install-deps.log 2>&1; then
  echo "install-deps: error: apt-get install failed; last lines of /tmp/cgpipe-install-deps.log:" >&2
  tail -n 20 /tmp/cgpipe-install-deps.log >&2
  exit 1
fi
echo "install-deps: installed ${#missing[@]} package(s)"
