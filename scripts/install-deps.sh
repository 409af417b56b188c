#!/usr/bin/env bash
# Installs every Debian package that ArborSLAM's build, tests, demo and benchmarks need.
# Idempotent: packages already installed are skipped, and apt-get update runs at most once.
# Usage: scripts/install-deps.sh [--bench] [--arm64]  (as root, or with sudo available)
#   --bench also installs PCL, the peer the registration benchmark compares against (about 1.5 GB
#   with VTK and Qt: kept out of `make test` and `make demo`, which never need it).
#   --arm64 also installs what `make test-arm64` needs: Debian's aarch64 cross compiler, qemu-user,
#   and Debian's arm64 packages of the libraries, unpacked into a sysroot (scripts/arm64-sysroot.sh
#   says why not beside the native ones). No ROS 1 for arm64: that build leaves the ROS 1 reader out.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ccache clang-format
  libeigen3-dev        # linear algebra (core)
  libnanoflann-dev     # KD-trees (core, loop, registration)
  libtbb-dev           # parallelism
  libceres-dev         # pose-graph optimisation (backend)
  libyaml-cpp-dev      # config and scene files (io)
  libcli11-dev         # the arbor CLI
  libspdlog-dev libfmt-dev
  nlohmann-json3-dev   # summary.json, eval --json
  libgeographiclib-dev # GNSS lat/lon/alt -> local ENU (io)
  libgtest-dev libgmock-dev
  libbenchmark-dev
  libpng-dev           # top-view pictures (sim)
  # ROS 2 bags with no ROS 2 (Debian 12 has none): MCAP chunks in zstd / lz4 (CRC32 from zlib),
  # rosbag2's SQLite storage
  libzstd-dev liblz4-dev libsqlite3-dev zlib1g-dev
  # PCD binary_compressed: the reference LZF codec (its sources are compiled into arbor_io)
  liblzf-dev
  # ROS1 (Debian's Noetic-era packages): bag input, the node under ros/ and its integration test
  librosbag-dev libroscpp-dev libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev
  libvisualization-msgs-dev libtf2-ros-dev libstd-srvs-dev libroslz4-dev
  ros-sensor-msgs ros-nav-msgs ros-geometry-msgs ros-visualization-msgs ros-std-srvs ros-tf2-msgs
  python3-roslaunch rosout python3-rosbag python3-rosservice python3-rostopic
  libjs-three          # three.js for the report's 3D map viewer (inlined into the HTML page)
  chromium             # headless browser test of the report
  clang libclang-rt-14-dev  # `make fuzz`: libFuzzer with ASan + UBSan (never used by `make test`)
)
# `make test-arm64`: the cross compiler and qemu-user here; the libraries' arm64 packages go into a
# sysroot (scripts/arm64-sysroot.sh), not beside the native ones.
arm64_packages=(g++-aarch64-linux-gnu qemu-user)
arm64=0
for arg in "$@"; do
  case "$arg" in
    --bench) packages+=(libpcl-dev) ;;  # the PCL peer in bench_registration only, never in the library
    --arm64) packages+=("${arm64_packages[@]}"); arm64=1 ;;
    *) echo "install-deps: unknown option '$arg' (expected --bench or --arm64)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  if [ "$arm64" -eq 1 ]; then exec bash "$(dirname "$0")/arm64-sysroot.sh"; fi
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done"
if [ "$arm64" -eq 1 ]; then exec bash "$(dirname "$0")/arm64-sysroot.sh"; fi
