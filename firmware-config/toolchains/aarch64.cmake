# Cross toolchain for aarch64 boards (Debian's aarch64-linux-gnu cross compiler). ctest runs the
# cross-built tests through qemu-user via CMAKE_CROSSCOMPILING_EMULATOR (scripts/ci/20-runtime-cross.sh).
# Configure with -DAAM_BUILD_DESKTOP=OFF -DAAM_BUILD_CAPTURE=OFF: the device build is the runtime,
# its tests and aam-play.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# AArch64 always has NEON (Advanced SIMD); no -march so the code runs on any ARMv8-A board.
# Target libraries come from the cross toolchain's own sysroot; header-only host packages
# (Catch2, stb) are found by explicit paths in the build files.
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
# Optional: -DAAM_SYSROOT=DIR, the board's own libraries unpacked from Debian packages (for DRM
# output: libdrm-dev and libdrm2, tests/qemu/fetch-debs.sh; firmware-config/README.md). Searched
# after the toolchain's own folder; pkg-config is pointed at it by tools/play/CMakeLists.txt.
set(AAM_SYSROOT "" CACHE PATH "Unpacked target packages (e.g. libdrm-dev), optional")
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES AAM_SYSROOT)
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu ${AAM_SYSROOT})
if(AAM_SYSROOT)
  # Programs run under qemu-user (the tests) find the sysroot's shared libraries too.
  set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-L;/usr/aarch64-linux-gnu;-E;LD_LIBRARY_PATH=${AAM_SYSROOT}/usr/lib/aarch64-linux-gnu)
else()
  set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-L;/usr/aarch64-linux-gnu)
endif()
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
