# Cross build for 64-bit ARM boards with Debian's aarch64-linux-gnu toolchain.
# Tests run under qemu-user with the cross sysroot (ctest uses CMAKE_CROSSCOMPILING_EMULATOR).
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(TRAVERSE_TRIPLE aarch64-linux-gnu)
include(${CMAKE_CURRENT_LIST_DIR}/cross-common.cmake)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64 -L /usr/${TRAVERSE_TRIPLE})
