mbc_test(inspect_test SOURCES inspect_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(inspect_test PRIVATE MBC_CLI="$<TARGET_FILE:mbc>")
add_dependencies(inspect_test mbc)
