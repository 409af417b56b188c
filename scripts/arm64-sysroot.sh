#!/usr/bin/env bash
# Builds the arm64 sysroot that `make test-arm64` compiles against and runs its tests in (under
# qemu-user): Debian 12's arm64 packages of every library ArborSLAM links, with their dependencies,
# unpacked into one folder. Called by `scripts/install-deps.sh --arm64`; idempotent (a sysroot
# made by this same script is kept).
#
# Why a sysroot and not the :arm64 packages installed beside the native ones (multiarch): in
# Debian 12, libceres-dev, libgoogle-glog-dev, libgflags-dev, libgeographiclib-dev and
# libyaml-cpp-dev are not co-installable across architectures; installing their arm64 builds makes
# apt remove the native ones (tried: it removed libceres-dev:amd64 and broke the native build).
# So apt resolves and downloads the arm64 packages with a state of its own (its own lists, an empty
# dpkg status, arm64 as its architecture) and dpkg unpacks them here: the host's packages are never
# touched.
# Usage: scripts/arm64-sysroot.sh [DIR]   (default: $ARBOR_ARM64_SYSROOT or /opt/arbor/sysroot-arm64)
set -euo pipefail

root="${1:-${ARBOR_ARM64_SYSROOT:-/opt/arbor/sysroot-arm64}}"
case "$root" in
  /* ) [ "$root" != "/" ] || { echo "arm64-sysroot: refusing to use / as the sysroot" >&2; exit 2; } ;;
  * ) echo "arm64-sysroot: the sysroot must be an absolute path, not '$root'" >&2; exit 2 ;;
esac
packages=(
  libc6-dev libstdc++-12-dev
  libeigen3-dev libnanoflann-dev libtbb-dev libceres-dev libyaml-cpp-dev libfmt-dev libgeographiclib-dev
  nlohmann-json3-dev libcli11-dev libgtest-dev libgmock-dev libpng-dev libzstd-dev liblz4-dev libsqlite3-dev
  zlib1g-dev liblzf-dev
)
stamp="$root/.arbor-sysroot"
want="$(sha256sum "$0" | cut -d' ' -f1)"  # this script (and so its package list) made it
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ]; then
  echo "arm64-sysroot: $root is up to date (${#packages[@]} packages and their dependencies)"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ] && ! mkdir -p "$root" 2>/dev/null; then SUDO="sudo"; fi
state="$root.apt"
$SUDO rm -rf "$root" "$state"
$SUDO mkdir -p "$root" "$state/lists/partial" "$state/archives/partial" "$state/dpkg"
$SUDO touch "$state/dpkg/status"
apt_opts=(
  -o "APT::Architecture=arm64" -o "APT::Architectures=arm64"
  -o "Dir::State=$state" -o "Dir::State::Lists=$state/lists" -o "Dir::State::status=$state/dpkg/status"
  -o "Dir::Cache=$state" -o "Dir::Cache::archives=$state/archives"
  -o "APT::Install-Recommends=0" -o "Debug::NoLocking=1" -qq
)
echo "arm64-sysroot: resolving and downloading ${#packages[@]} arm64 packages and their dependencies"
$SUDO apt-get "${apt_opts[@]}" update
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get "${apt_opts[@]}" install -y --download-only "${packages[@]}"

# Debian 12 is merged-/usr: /lib and /bin are links into /usr. Made first, so that packages that
# still ship files under /lib put them where the linker and qemu's loader look.
for d in bin sbin lib; do $SUDO mkdir -p "$root/usr/$d" && $SUDO ln -sfn "usr/$d" "$root/$d"; done
n=0
for deb in "$state"/archives/*.deb; do
  $SUDO dpkg-deb -x "$deb" "$root"
  n=$((n + 1))
done
# Absolute symbolic links point into the host; make them point into the sysroot.
while IFS= read -r link; do
  target="$(readlink "$link")"
  case "$target" in
    /*) $SUDO ln -sfn "$root$target" "$link" ;;
  esac
done < <(find "$root" -type l)
# CMake package files that name libraries or headers by absolute path (Ceres names LAPACK and BLAS
# so) would send the linker to the host's /usr: point them into the sysroot.
grep -rlZE '["; ]/usr/(lib/aarch64-linux-gnu|include)' --include='*.cmake' "$root/usr/lib" "$root/usr/share" |
  xargs -0 -r $SUDO sed -i -E "s#([\"; ])/usr/(lib/aarch64-linux-gnu|include)#\\1$root/usr/\\2#g"
# BLAS and LAPACK are chosen by update-alternatives when installed (links in /etc/alternatives);
# unpacked, the provider's libraries stay in its own folder. Link them where the linker looks.
libdir="$root/usr/lib/aarch64-linux-gnu"
for lib in "$libdir"/{blas,lapack,atlas,openblas-pthread}/lib{blas,lapack}.so*; do
  [ -e "$lib" ] || continue
  name="$(basename "$lib")"
  [ -e "$libdir/$name" ] || $SUDO ln -s "$(basename "$(dirname "$lib")")/$name" "$libdir/$name"
done
echo "$want" | $SUDO tee "$stamp" >/dev/null
$SUDO rm -rf "$state/archives"
echo "arm64-sysroot: $n packages unpacked into $root ($(du -sh "$root" | cut -f1))"
