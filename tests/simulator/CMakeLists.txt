# Simulator tests: scenario parser, contact physics, the biped system, and one
# multi-process LCM run inside a private network namespace.
mbc_test(scenario_test SOURCES scenario_test.cpp LIBS mbc_scenario)
mbc_test(command_check_test SOURCES command_check_test.cpp LIBS mbc_sim_messages)

add_executable(lcm_responder lcm_responder.cpp)
target_link_libraries(lcm_responder PRIVATE mbc_lcmtypes mbc_bus)
mbc_warnings(lcm_responder)
target_compile_options(lcm_responder PRIVATE -fno-strict-aliasing)  # see simulator/CMakeLists.txt

mbc_test(contact_test SOURCES contact_test.cpp LIBS mbc_sim_core)
mbc_test(simulator_test SOURCES simulator_test.cpp LIBS mbc_sim_core)
mbc_test(mbc_sim_lcm_test SOURCES mbc_sim_lcm_test.cpp LIBS nlohmann_json::nlohmann_json mbc_process SERIAL
  TIMING_TESTS "MbcSimProcess.Realtime*:MbcSimProcess.WithoutTheHoldLimit*")
add_dependencies(mbc_sim_lcm_test mbc-sim lcm_responder)
mbc_test(simulator_alloc_test SOURCES simulator_alloc_test.cpp LIBS mbc_sim_core mbc_test_support)
mbc_test(cross_model_test SOURCES cross_model_test.cpp LIBS mbc_sim_core mbc_controller mbc_paths)
mbc_test(estimator_sim_test SOURCES estimator_sim_test.cpp LIBS mbc_sim_core mbc_estimator)
mbc_test(sim_service_test SOURCES sim_service_test.cpp LIBS mbc_sim_service nlohmann_json::nlohmann_json)
mbc_test(sensors_test SOURCES sensors_test.cpp LIBS mbc_sensors mbc_test_support)
mbc_test(simulator_sensors_test SOURCES simulator_sensors_test.cpp
  LIBS mbc_sim_core Eigen3::Eigen urdfdom::urdfdom_model)
mbc_test(sim_options_test SOURCES sim_options_test.cpp LIBS mbc_sim_service)
