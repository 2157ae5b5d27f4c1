# mbc monitor: channel statistics (tested library) and the terminal view.
add_library(mbc_monitor src/channel_stats.cpp)
target_include_directories(mbc_monitor PUBLIC include)
target_link_libraries(mbc_monitor PUBLIC mbc_msgs nlohmann_json::nlohmann_json PRIVATE mbc_bus)
mbc_warnings(mbc_monitor)

set(CURSES_NEED_WIDE TRUE)
find_package(Curses REQUIRED)
add_library(mbc_monitor_ui src/monitor_ui.cpp)
target_include_directories(mbc_monitor_ui PUBLIC include)
target_include_directories(mbc_monitor_ui SYSTEM PRIVATE ${CURSES_INCLUDE_DIRS})
target_link_libraries(mbc_monitor_ui PUBLIC mbc_monitor mbc_bus PRIVATE ${CURSES_LIBRARIES})
mbc_warnings(mbc_monitor_ui)
