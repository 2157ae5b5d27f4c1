# mbc replay: a log onto a bus with the log's timing, or through the
# controller library to compare with the logged commands.
add_library(mbc_replay src/replay.cpp src/through_controller.cpp)
target_include_directories(mbc_replay PUBLIC include)
target_link_libraries(mbc_replay PUBLIC mbc_controller mbc_controller_service mbc_inspect mbc_bus nlohmann_json::nlohmann_json)
mbc_warnings(mbc_replay)
