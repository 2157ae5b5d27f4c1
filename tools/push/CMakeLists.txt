# mbc push: push scripts and their publication on MBC_PUSH.
add_library(mbc_push src/push_script.cpp)
target_include_directories(mbc_push PUBLIC include)
target_link_libraries(mbc_push PRIVATE mbc_scenario mbc_yaml)
mbc_warnings(mbc_push)
