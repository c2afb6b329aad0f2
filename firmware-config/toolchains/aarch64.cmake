# Cross toolchain for aarch64 boards (Debian's aarch64-linux-gnu cross compiler). ctest runs the
# cross-built tests through qemu-user via CMAKE_CROSSCOMPILING_EMULATOR (scripts/ci/20-runtime-cross.sh).
# Configure with -DAAM_BUILD_DESKTOP=OFF -DAAM_BUILD_CAPTURE=OFF: the device build is the runtime,
# its tests and aam-play.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
# AArch64 always has NEON (Advanced SIMD); no -march so the code runs on any ARMv8-A board.
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64;-L;/usr/aarch64-linux-gnu)
# Target libraries come from the cross toolchain's own sysroot; header-only host packages
# (Catch2, stb) are found by explicit paths in the build files.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
