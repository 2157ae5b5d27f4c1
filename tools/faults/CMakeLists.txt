# mbc faults: the seeded fault injector between the simulator and the controller.
add_library(mbc_faults src/fault_spec.cpp src/fault_relay.cpp src/fault_injector.cpp
  src/sensor_faults.cpp)
target_include_directories(mbc_faults PUBLIC include)
target_link_libraries(mbc_faults
  PUBLIC nlohmann_json::nlohmann_json mbc_lcmtypes
  PRIVATE mbc_bus mbc_yaml)
mbc_warnings(mbc_faults)
