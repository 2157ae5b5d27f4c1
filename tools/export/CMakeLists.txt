# mbc export: one CSV per channel of an LCM log.
add_library(mbc_export src/csv_export.cpp)
target_include_directories(mbc_export PUBLIC include)
target_link_libraries(mbc_export PUBLIC mbc_msgs)
mbc_warnings(mbc_export)
