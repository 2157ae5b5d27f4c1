# mbc record: lcm-logger on a bus, then the sequence-number check of the log.
add_library(mbc_record src/log_gaps.cpp src/recorder.cpp)
target_include_directories(mbc_record PUBLIC include)
target_link_libraries(mbc_record PUBLIC mbc_msgs mbc_bus PRIVATE mbc_process)
mbc_warnings(mbc_record)
