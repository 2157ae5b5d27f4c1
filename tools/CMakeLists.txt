add_subdirectory(inspect)
add_subdirectory(push)
add_subdirectory(run)

add_executable(mbc mbc/main.cpp mbc/cmd_push.cpp)
target_link_libraries(mbc PRIVATE mbc_inspect mbc_run mbc_push mbc_bus mbc_controller CLI11::CLI11 mbc_paths)
target_compile_definitions(mbc PRIVATE
  MBC_SIM_EXE="$<TARGET_FILE:mbc-sim>"
  MBC_CONTROLLER_EXE="$<TARGET_FILE:mbc-controller>")
add_dependencies(mbc mbc-sim mbc-controller)
mbc_warnings(mbc)
