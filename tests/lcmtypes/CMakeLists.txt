mbc_test(lcm_roundtrip_test SOURCES lcm_roundtrip_test.cpp LIBS mbc_bus)

add_executable(lcm_echo lcm_echo.cpp)
target_link_libraries(lcm_echo PRIVATE mbc_bus)
mbc_warnings(lcm_echo)
mbc_test(lcm_bus_test SOURCES lcm_bus_test.cpp LIBS mbc_bus mbc_process NETNS)
target_compile_definitions(lcm_bus_test PRIVATE MBC_LCM_ECHO="$<TARGET_FILE:lcm_echo>")
add_dependencies(lcm_bus_test lcm_echo)
