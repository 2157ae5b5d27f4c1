# Fuzz targets (docs/reliability.md, Fuzzing). With MBC_FUZZ=ON (clang) each
# is a libFuzzer binary, run by scripts/fuzz.sh; in every other build the
# same entry point replays the seed corpus in corpus/NAME as a ctest, so that
# an input that once broke a target stays a regression test.
function(mbc_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  set(target fuzz_${name})
  if(MBC_FUZZ)
    add_executable(${target} ${ARG_SOURCES})
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${ARG_SOURCES} corpus_main.cpp)
    add_test(NAME fuzz_corpus.${name}
             COMMAND ${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    set_tests_properties(fuzz_corpus.${name} PROPERTIES LABELS fuzz)
  endif()
  mbc_warnings(${target})
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} mbc_paths)
endfunction()

mbc_fuzz_target(state SOURCES fuzz_state.cpp LIBS mbc_controller_service)
mbc_fuzz_target(command SOURCES fuzz_command.cpp LIBS mbc_sim_messages mbc_bus)
mbc_fuzz_target(scenario SOURCES fuzz_scenario.cpp LIBS mbc_scenario)
mbc_fuzz_target(push_script SOURCES fuzz_push_script.cpp LIBS mbc_push)
mbc_fuzz_target(urdf SOURCES fuzz_urdf.cpp LIBS mbc_controller mbc_yaml)
mbc_fuzz_target(robot_file SOURCES fuzz_robot_file.cpp LIBS mbc_controller mbc_yaml)
mbc_fuzz_target(tick SOURCES fuzz_tick.cpp LIBS mbc_controller)
mbc_fuzz_target(sensors SOURCES fuzz_sensors.cpp LIBS mbc_sensors)
mbc_fuzz_target(estimator SOURCES fuzz_estimator.cpp LIBS mbc_estimator)
