# Warnings on our own targets, as errors unless MBC_WERROR is off.
function(mbc_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic
    $<$<CXX_COMPILER_ID:GNU>:-Wshadow=local> $<$<BOOL:${MBC_WERROR}>:-Werror>)
endfunction()

# mbc_test(NAME SOURCES file... LIBS lib... [NETNS] [SERIAL] [LONG] [TIMING]
#          [TIMING_TESTS gtest-filter])
# Adds a GoogleTest executable and registers its tests with CTest. NETNS links
# the main that moves the whole test process into a private loopback-only
# network namespace before any test runs (for tests that open LCM sockets).
# SERIAL runs its tests alone (end-to-end runs and wall-clock measurements on
# a 2-core machine). LONG labels its tests `long`: whole scenarios run end to
# end, which the sanitizer run leaves out (ctest -LE 'long|timing').
# TIMING labels its tests `timing` instead of `unit`: they time the wall
# clock (a realtime run, a rate, a latency), so they run alone (as SERIAL)
# and the sanitizer run, whose instrumented processes keep no schedule,
# leaves them out. TIMING_TESTS labels only the tests its GoogleTest filter
# matches, the others as usual: positive patterns only, `:`-separated (e.g.
# `MbcSimProcess.Realtime*:MbcSimProcess.WithoutTheHoldLimit*`), since the
# others are found with the filter negated.
function(mbc_test name)
  cmake_parse_arguments(ARG "NETNS;SERIAL;LONG;TIMING" "TIMING_TESTS" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  mbc_warnings(${name})
  if(ARG_NETNS)
    target_link_libraries(${name} PRIVATE mbc_netns_gtest_main)
  else()
    target_link_libraries(${name} PRIVATE GTest::gtest_main)
  endif()
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock mbc_paths)
  set(serial FALSE)
  if(ARG_SERIAL)
    set(serial TRUE)
  endif()
  set(labels unit)
  if(ARG_LONG)
    set(labels long)
  endif()
  if(ARG_TIMING)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
      PROPERTIES ENVIRONMENT "MBC_TEST=1" RUN_SERIAL TRUE LABELS timing)
  elseif(ARG_TIMING_TESTS)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${ARG_TIMING_TESTS}"
      PROPERTIES ENVIRONMENT "MBC_TEST=1" RUN_SERIAL TRUE LABELS timing)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${ARG_TIMING_TESTS}"
      PROPERTIES ENVIRONMENT "MBC_TEST=1" RUN_SERIAL ${serial} LABELS ${labels})
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
      PROPERTIES ENVIRONMENT "MBC_TEST=1" RUN_SERIAL ${serial} LABELS ${labels})
  endif()
endfunction()
