# LCM transport helpers shared by the processes and tools: the private
# loopback-only network namespace, the default URL, channel names, and the
# typed lock-free inbox that decodes and counts, the crc32 seal (zlib's), and
# the real-time scheduling of the loops and the tools.
add_library(mbc_bus
  src/netns.cpp
  src/lcm_url.cpp
  src/seal.cpp
  src/realtime.cpp)
target_include_directories(mbc_bus PUBLIC include)
target_link_libraries(mbc_bus PUBLIC mbc_lcmtypes PkgConfig::LCM Threads::Threads PRIVATE ZLIB::ZLIB)
mbc_warnings(mbc_bus)
