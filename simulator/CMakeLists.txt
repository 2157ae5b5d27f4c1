# The simulator: scenario parser, Simbody core (no LCM), and the mbc-sim service and process.

add_library(mbc_scenario src/scenario.cpp)
target_include_directories(mbc_scenario PUBLIC include)
target_link_libraries(mbc_scenario PRIVATE mbc_yaml mbc_paths)
mbc_warnings(mbc_scenario)

# The sensors' configuration (config/sensors.yaml) and noise model (no Simbody).
add_library(mbc_sensors src/sensors.cpp)
target_include_directories(mbc_sensors PUBLIC include)
target_link_libraries(mbc_sensors PRIVATE mbc_yaml mbc_paths)
mbc_warnings(mbc_sensors)

add_library(mbc_sim_core src/world.cpp src/simulator.cpp)
target_include_directories(mbc_sim_core PUBLIC include)
target_include_directories(mbc_sim_core SYSTEM PUBLIC ${Simbody_INCLUDE_DIR})
target_link_libraries(mbc_sim_core
  PUBLIC mbc_scenario mbc_sensors SimTKsimbody SimTKmath SimTKcommon
  PRIVATE Eigen3::Eigen mbc_models urdfdom::urdfdom_model mbc_paths)
mbc_warnings(mbc_sim_core)
# GCC 12 at -O3 reports false -Warray-bounds inside Simbody's Vec/Mat templates.
target_compile_options(mbc_sim_core PUBLIC -Wno-array-bounds)

# The decoding and checking of incoming commands and pushes (no socket).
add_library(mbc_sim_messages src/command_check.cpp)
target_include_directories(mbc_sim_messages PUBLIC include)
target_link_libraries(mbc_sim_messages PUBLIC mbc_lcmtypes mbc_bus)
mbc_warnings(mbc_sim_messages)

# The LCM service around the core (mailbox, lockstep and realtime loops,
# summary, mbc-sim's options): mbc_sim_service and mbc-sim.
add_library(mbc_sim_service service/src/command_mailbox.cpp service/src/sim_service.cpp
  service/src/sim_options.cpp)
target_include_directories(mbc_sim_service PUBLIC service/include)
target_link_libraries(mbc_sim_service
  PUBLIC mbc_sim_core mbc_sim_messages mbc_lcmtypes mbc_bus Threads::Threads
  PRIVATE nlohmann_json::nlohmann_json CLI11::CLI11)
mbc_warnings(mbc_sim_service)

add_executable(mbc-sim service/src/main.cpp)
target_link_libraries(mbc-sim PRIVATE mbc_sim_service CLI11::CLI11)
mbc_warnings(mbc-sim)

# Debian's Simbody looks for the visualizer as simbody-visualizer_d next to
# the executable first.
set(MBC_SIMBODY_VISUALIZER /usr/lib/x86_64-linux-gnu/simbody/libexec/simbody-visualizer)
if(EXISTS ${MBC_SIMBODY_VISUALIZER})
  add_custom_command(TARGET mbc-sim POST_BUILD
    COMMAND ${CMAKE_COMMAND} -E create_symlink ${MBC_SIMBODY_VISUALIZER}
            $<TARGET_FILE_DIR:mbc-sim>/simbody-visualizer_d
    COMMENT "simbody-visualizer_d symlink next to mbc-sim")
endif()
