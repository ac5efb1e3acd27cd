#!/usr/bin/env bash
# gv setup for a fresh Debian 12 machine: installs the build dependencies (idempotent), builds
# everything (Release), and runs the main job on the bundled default input (`gv demo`, then
# `gv play --emulated`).
#   scripts/setup.sh              install, build, run the demo
#   scripts/setup.sh --deps-only  install only
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  cmake ninja-build g++ pkg-config xxd
  libgtest-dev libbenchmark-dev   # GoogleTest, Google Benchmark
  libeigen3-dev libssl-dev        # encoder linear algebra; MD5 for frame digests
  libsuitesparse-dev              # KLU: the sparse LU of the cut and the parametrization (host/param.cpp)
  libtbb-dev                      # the thread pool of the fast kernels (fast/)
  libpng-dev                      # geometry-image previews
  libtinygltf-dev                 # glTF 2.0 input
  nlohmann-json3-dev              # JSON files and --json output
  libcli11-dev                    # the command line's option tables
  pybind11-dev python3-dev python3-numpy  # the Python module (python/) and its test
  help2man man-db bash-completion # the installed man page and completion (lib/)
  clang libclang-rt-14-dev        # libFuzzer targets and the sanitizer build (tests/fuzz)
  draco gltfpack                  # the per-frame and morph-target baselines of scripts/results.sh
  libmeshoptimizer-dev            # reading gltfpack's compressed glTF (EXT_meshopt_compression, host/gltf.cpp)
  libdraco-dev                    # the original-connectivity layer's faces (model/vertex.cpp, §17)
  python3                         # scripts/regtool.py (register contract), yosys-smtbmc
  yosys nextpnr-ice40             # synthesis figures, place and route (scripts/hardware.sh)
  fpga-icestorm                   # icepack: the board's bitstream (scripts/hardware.sh)
  z3                              # the SMT solver of the formal checks (yosys-smtbmc)
  verilator libsystemc-dev        # RTL and HLS co-simulation, the platform model (SystemC TLM)
  gnuplot-nox                     # gv estimate --plot
  libusb-1.0-0-dev                # device transport
  emscripten                      # the model in WebAssembly for the web player (web/)
  libcpp-httplib-dev              # gv view's web server
  chromium                        # the web player's browser tests (tests/web)
  libumockdev-dev umockdev        # the emulated board (host/usb_board.cpp)
  gcc-riscv64-unknown-elf picolibc-riscv64-unknown-elf qemu-system-misc  # the firmware on RV32 under QEMU
  time                            # peak memory in scripts/memory.sh
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "setup: all build dependencies present"
fi
# From npm: the Khronos glTF validator, which the glTF tests run on gv decode's output, and the web
# player's three.js and spark-md5 (vendored into the site by the build) with playwright-core, which
# drives Chromium in its tests.
if [ ! -f tests/gltf/node_modules/gltf-validator/package.json ] || [ ! -f web/node_modules/three/package.json ] ||
   [ ! -f web/node_modules/playwright-core/package.json ] || [ ! -f web/node_modules/spark-md5/package.json ]; then
  if ! command -v npm >/dev/null; then
    echo "setup: installing nodejs npm"
    SUDO=""
    if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends nodejs npm
  fi
  echo "setup: installing the glTF validator (npm, tests/gltf/package-lock.json)"
  npm ci --prefix tests/gltf --no-audit --no-fund --loglevel=error
  echo "setup: installing three, spark-md5 and playwright-core (npm, web/package-lock.json)"
  npm ci --prefix web --no-audit --no-fund --loglevel=error
fi
[ "${1:-}" = "--deps-only" ] && exit 0

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build
echo
build/host/gv demo -o build/gv-demo.gv --overwrite  # the demo replaces its own earlier output
echo
build/host/gv play build/gv-demo.gv --emulated  # the same file through libusb, the firmware and the RTL core
echo
echo "setup: to watch it in a browser, run: build/host/gv view build/gv-demo.gv (docs/web.md)"
