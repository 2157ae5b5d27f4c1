# mbc run: the private bus, process supervision and the run summary.
add_library(mbc_run src/private_bus.cpp src/summary.cpp src/controller_config.cpp src/launcher.cpp
  src/snapshots.cpp src/in_process.cpp)
target_include_directories(mbc_run PUBLIC include)
target_link_libraries(mbc_run
  PUBLIC mbc_controller mbc_bus mbc_scenario mbc_process nlohmann_json::nlohmann_json
  PRIVATE mbc_paths mbc_faults mbc_controller_service mbc_sim_service mbc_record mbc_models mbc_yaml)
mbc_warnings(mbc_run)
