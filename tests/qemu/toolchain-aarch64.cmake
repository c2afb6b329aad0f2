# Cross toolchain for the aarch64 qemu test: Debian's g++-aarch64-linux-gnu plus a sysroot of
# unpacked arm64 packages (tests/qemu/fetch-debs.sh) given as -DAAM_SYSROOT=DIR. Libraries,
# headers and CMake package files come only from the sysroot and the toolchain's own
# /usr/aarch64-linux-gnu, never from the host's /usr (its headers would shadow the cross ones).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(AAM_SYSROOT "" CACHE PATH "Unpacked arm64 packages")
# try_compile runs in the same process and reads this file again: hand it the sysroot, or its
# pass would reset the pkg-config environment below to an empty sysroot.
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES AAM_SYSROOT)
set(CMAKE_FIND_ROOT_PATH ${AAM_SYSROOT} /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)
# usr/lib too: some Debian libraries GDAL needs (armadillo, ogdi, hdf4) are not in the multiarch folder.
set(_aam_libdirs ${AAM_SYSROOT}/usr/lib/aarch64-linux-gnu ${AAM_SYSROOT}/lib/aarch64-linux-gnu ${AAM_SYSROOT}/usr/lib)
string(REPLACE ";" ":" _aam_rpath_link "${_aam_libdirs}")
# Debian's multiarch headers (openssl/opensslconf.h, ...) live in usr/include/aarch64-linux-gnu,
# which the cross compiler does not search on its own: searched last, after its own headers.
if(AAM_SYSROOT)
  set(CMAKE_C_FLAGS_INIT "-idirafter ${AAM_SYSROOT}/usr/include/aarch64-linux-gnu")
  set(CMAKE_CXX_FLAGS_INIT "-idirafter ${AAM_SYSROOT}/usr/include/aarch64-linux-gnu")
endif()
set(CMAKE_EXE_LINKER_FLAGS_INIT "-Wl,-rpath-link,${_aam_rpath_link}")
set(CMAKE_SHARED_LINKER_FLAGS_INIT "-Wl,-rpath-link,${_aam_rpath_link}")
# pkg-config must not offer the host's libraries (libcamera stays off in this build).
set(ENV{PKG_CONFIG_LIBDIR} ${AAM_SYSROOT}/usr/lib/aarch64-linux-gnu/pkgconfig)
set(ENV{PKG_CONFIG_SYSROOT_DIR} ${AAM_SYSROOT})
# The guest finds the sysroot's shared libraries (OpenCV, liblo, ...) through its own
# LD_LIBRARY_PATH (-E: the host's qemu itself must not see it).
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/aarch64-linux-gnu)
if(AAM_SYSROOT)
  list(APPEND CMAKE_CROSSCOMPILING_EMULATOR -E LD_LIBRARY_PATH=${_aam_rpath_link})
endif()
