# Google Benchmarks (not part of ctest). Run: build/tests/benchmarks/<name>.
function(mbc_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  mbc_warnings(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark mbc_paths)
endfunction()
mbc_benchmark(dynamics_benchmark SOURCES dynamics_benchmark.cpp LIBS mbc_controller)
mbc_benchmark(tick_benchmark SOURCES tick_benchmark.cpp LIBS mbc_controller)
mbc_benchmark(solvers_benchmark SOURCES solvers_benchmark.cpp LIBS mbc_controller)
mbc_benchmark(sim_benchmark SOURCES sim_benchmark.cpp LIBS mbc_sim_core mbc_process nlohmann_json::nlohmann_json)
mbc_benchmark(roundtrip_benchmark SOURCES roundtrip_benchmark.cpp
  LIBS mbc_bus mbc_sim_core mbc_process nlohmann_json::nlohmann_json Threads::Threads)
add_dependencies(roundtrip_benchmark mbc-controller)
