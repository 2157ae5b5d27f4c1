# The JSON reports behind `mbc inspect` (DESIGN.md "Inspection" contract).
add_library(mbc_inspect src/inspect.cpp)
target_include_directories(mbc_inspect PUBLIC include)
target_link_libraries(mbc_inspect PUBLIC mbc_controller nlohmann_json::nlohmann_json)
mbc_warnings(mbc_inspect)
