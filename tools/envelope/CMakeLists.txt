# mbc envelope and mbc ground-envelope: the largest survivable push per
# direction, the largest ridden support motion per period, by bisection over runs.
add_library(mbc_envelope src/envelope.cpp src/ground.cpp)
target_include_directories(mbc_envelope PUBLIC include)
target_link_libraries(mbc_envelope PUBLIC mbc_scenario nlohmann_json::nlohmann_json
  PRIVATE mbc_process yaml-cpp Threads::Threads)
mbc_warnings(mbc_envelope)
