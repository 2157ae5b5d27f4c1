add_subdirectory(inspect)

add_executable(mbc mbc/main.cpp)
target_link_libraries(mbc PRIVATE mbc_inspect mbc_controller CLI11::CLI11)
mbc_warnings(mbc)
