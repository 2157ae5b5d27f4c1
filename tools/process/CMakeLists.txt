# Starting processes: Spawn() on posix_spawnp, and the Child that waits for and signals them.
add_library(mbc_process src/spawn.cpp)
target_include_directories(mbc_process PUBLIC include)
mbc_warnings(mbc_process)
