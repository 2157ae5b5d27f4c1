# Allocation counter: replaces the global operator new for the test binary.
add_library(mbc_test_support STATIC alloc_counter.cpp)
target_include_directories(mbc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mbc_test_support PUBLIC mbc_process)  # run_command.h
mbc_warnings(mbc_test_support)

# GoogleTest main that first enters a private loopback-only network namespace.
add_library(mbc_netns_gtest_main STATIC netns_gtest_main.cpp)
target_link_libraries(mbc_netns_gtest_main PUBLIC mbc_bus GTest::gtest)
mbc_warnings(mbc_netns_gtest_main)
