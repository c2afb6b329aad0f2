# Cross toolchain for armhf boards (Debian's arm-linux-gnueabihf cross compiler). ctest runs the
# cross-built tests through qemu-user via CMAKE_CROSSCOMPILING_EMULATOR (scripts/ci/20-runtime-cross.sh).
# Configure with -DAAM_BUILD_DESKTOP=OFF -DAAM_BUILD_CAPTURE=OFF: the device build is the runtime,
# its tests and aam-play.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR armv7l)
set(CMAKE_C_COMPILER arm-linux-gnueabihf-gcc)
set(CMAKE_CXX_COMPILER arm-linux-gnueabihf-g++)
set(CMAKE_C_FLAGS_INIT "-march=armv7-a -mfpu=neon-vfpv4 -mfloat-abi=hard")
set(CMAKE_CXX_FLAGS_INIT "-march=armv7-a -mfpu=neon-vfpv4 -mfloat-abi=hard")
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm;-L;/usr/arm-linux-gnueabihf)
# Target libraries come from the cross toolchain's own sysroot; header-only host packages
# (Catch2, stb) are found by explicit paths in the build files.
set(CMAKE_FIND_ROOT_PATH /usr/arm-linux-gnueabihf)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
