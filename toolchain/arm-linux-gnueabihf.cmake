# Cross build for 32-bit ARM boards (armhf: ARMv7, hard float) with Debian's toolchain.
# Watch for: 32-bit long and time_t, unsigned char.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(TRAVERSE_TRIPLE arm-linux-gnueabihf)
include(${CMAKE_CURRENT_LIST_DIR}/cross-common.cmake)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-arm -L /usr/${TRAVERSE_TRIPLE})
