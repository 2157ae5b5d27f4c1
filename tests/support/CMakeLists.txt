# Allocation counter: replaces the global operator new for the test binary.
add_library(mbc_test_support STATIC alloc_counter.cpp)
target_include_directories(mbc_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
mbc_warnings(mbc_test_support)
