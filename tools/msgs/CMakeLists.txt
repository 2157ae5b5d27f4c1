# The mbc message types by fingerprint: names, exact decoding and flattened
# fields (q_0..q_18) for the tools that show, export or check any message.
add_library(mbc_msgs src/message_types.cpp)
target_include_directories(mbc_msgs PUBLIC include)
target_link_libraries(mbc_msgs PUBLIC mbc_bus)
mbc_warnings(mbc_msgs)
