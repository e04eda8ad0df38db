# Shared part of the cross toolchain files. Debian's cross compilers search the multiarch
# include and library folders themselves, so header-only host packages (toml++, Eigen, CLI11)
# are usable as they are; libraries with binaries come from /usr/lib/${TRAVERSE_TRIPLE}.
set(CMAKE_C_COMPILER ${TRAVERSE_TRIPLE}-gcc)
set(CMAKE_CXX_COMPILER ${TRAVERSE_TRIPLE}-g++)
# /opt/traverse-cross/<triple> holds libraries unpacked from Debian's arm packages by setup.sh.
set(CMAKE_FIND_ROOT_PATH /usr/${TRAVERSE_TRIPLE} /usr/lib/${TRAVERSE_TRIPLE} /opt/traverse-cross/${TRAVERSE_TRIPLE})
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)
