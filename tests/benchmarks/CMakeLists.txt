# Google Benchmarks (not part of ctest). Run: build/tests/benchmarks/<name>.
function(mbc_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  mbc_warnings(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark mbc_paths)
endfunction()
mbc_benchmark(sim_benchmark SOURCES sim_benchmark.cpp LIBS mbc_sim_core nlohmann_json::nlohmann_json)
