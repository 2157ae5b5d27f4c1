add_subdirectory(process)
add_subdirectory(inspect)
add_subdirectory(push)
add_subdirectory(envelope)
add_subdirectory(run)
add_subdirectory(msgs)
add_subdirectory(record)
add_subdirectory(export)
add_subdirectory(replay)
add_subdirectory(monitor)
add_subdirectory(spy)
add_subdirectory(plot)
add_subdirectory(faults)

add_executable(mbc mbc/main.cpp mbc/cmd_push.cpp mbc/cmd_envelope.cpp mbc/cmd_ground_envelope.cpp mbc/cmd_common.cpp mbc/cmd_record.cpp mbc/cmd_export.cpp
  mbc/cmd_replay.cpp mbc/cmd_monitor.cpp mbc/cmd_spy.cpp mbc/cmd_plot.cpp mbc/cmd_faults.cpp)
target_link_libraries(mbc PRIVATE mbc_inspect mbc_run mbc_controller CLI11::CLI11 mbc_paths
  mbc_record mbc_export mbc_replay mbc_monitor_ui mbc_spy mbc_plot mbc_scenario mbc_push mbc_bus mbc_envelope mbc_faults
  mbc_process mbc_models mbc_yaml)
target_compile_definitions(mbc PRIVATE
  MBC_SIM_EXE="$<TARGET_FILE:mbc-sim>"
  MBC_CONTROLLER_EXE="$<TARGET_FILE:mbc-controller>")
add_dependencies(mbc mbc-sim mbc-controller)
mbc_warnings(mbc)
