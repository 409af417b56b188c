# Cross-compiling for 64-bit ARM (a Jetson AGX Xavier / Orin, a Raspberry Pi 4/5, any aarch64 Linux)
# with Debian's cross toolchain and Debian's arm64 packages of the libraries:
# `scripts/install-deps.sh --arm64` installs both, then `make test-arm64`.
#
# CPU flags: none beyond the compiler's default (-march=armv8-a), so the binaries run on every
# aarch64 board. Never -march=native in a build meant for another machine: it means "this build
# machine's CPU". To tune for one board, name its CPU, e.g. -DCMAKE_CXX_FLAGS=-mcpu=carmel (Xavier)
# or -mcpu=cortex-a78ae (Orin); results may then differ from the generic build's in the last bits
# (fused multiply-adds), within the tests' tolerances.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

# The libraries: Debian 12's arm64 packages unpacked into a sysroot by scripts/arm64-sysroot.sh
# (why not multiarch: see there). -DARBOR_ARM64_SYSROOT=DIR or $ARBOR_ARM64_SYSROOT moves it.
if(NOT ARBOR_ARM64_SYSROOT)
  if(DEFINED ENV{ARBOR_ARM64_SYSROOT})
    set(ARBOR_ARM64_SYSROOT $ENV{ARBOR_ARM64_SYSROOT})
  else()
    set(ARBOR_ARM64_SYSROOT /opt/arbor/sysroot-arm64)
  endif()
endif()
if(NOT EXISTS ${ARBOR_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/libceres.so)
  message(FATAL_ERROR "no arm64 sysroot at ${ARBOR_ARM64_SYSROOT}: run scripts/install-deps.sh --arm64")
endif()
set(CMAKE_TRY_COMPILE_PLATFORM_VARIABLES ARBOR_ARM64_SYSROOT)
set(CMAKE_SYSROOT ${ARBOR_ARM64_SYSROOT})
set(CMAKE_FIND_ROOT_PATH ${ARBOR_ARM64_SYSROOT})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config answers from the sysroot's .pc files, with the sysroot in front of their paths.
set(ENV{PKG_CONFIG_LIBDIR}
    "${ARBOR_ARM64_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig:${ARBOR_ARM64_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_SYSROOT_DIR} ${ARBOR_ARM64_SYSROOT})

# Test binaries (and gtest_discover_tests, which lists a binary's tests at build time) run under
# qemu-user, with the sysroot's loader and libraries.
find_program(ARBOR_QEMU_AARCH64 qemu-aarch64 REQUIRED)
set(CMAKE_CROSSCOMPILING_EMULATOR ${ARBOR_QEMU_AARCH64} -L ${ARBOR_ARM64_SYSROOT})
