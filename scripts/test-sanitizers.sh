#!/usr/bin/env bash
# The test suite again under sanitizers (docs/reliability.md, Sanitizers):
#  1. build-asan/: every target with AddressSanitizer + UndefinedBehaviorSanitizer
#     (clang 14, -O1: every UBSan check on, and twice as fast a build as gcc's),
#     then ctest without the labels `long` (the end-to-end runs of
#     whole scenarios, which the main suite runs) and `timing` (the tests that
#     time the wall clock: an instrumented process keeps no schedule);
#  2. build-tsan/: mbc-controller, mbc-sim and their multi-process tests
#     (controller_service_test, mbc_sim_lcm_test) but the `timing` ones, and
#     sim_service_test, with ThreadSanitizer: the controller service's I/O and
#     control threads and the simulator's receive and simulation threads, each
#     against the test's LCM peer in a private network namespace
#     (sim_service_test: in process, over memq://).
# A sanitizer report of any process, children included, fails its test.
# Warnings are not errors here (GCC warns falsely with the sanitizers); the
# Release build keeps that gate.
#   scripts/test-sanitizers.sh [asan|tsan]...   (default: both)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
jobs=$(nproc 2>/dev/null || echo 2)
((jobs > 2)) && jobs=2
which=("$@")
((${#which[@]})) || which=(asan tsan)

bash "$root/scripts/install-deps.sh"

# Runs ctest in build dir $1 with the sanitizer options in the environment.
# A report ends the process that has it (halt_on_error; TSan exits 66), and
# the tests check their processes' exit statuses.
run_ctest() {
  local build=$1
  shift
  (
    cd "$build"
    export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1"
    export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
    export TSAN_OPTIONS="halt_on_error=0:exitcode=66:second_deadlock_stack=1"
    export LSAN_OPTIONS="suppressions=$root/tests/sanitizers/lsan.supp:print_suppressions=0"
    ctest --output-on-failure --timeout 900 -j 2 "$@"
  )
}

for w in "${which[@]}"; do
  case $w in
    asan)
      build=$root/build-asan
      start=$(date +%s)
      CC=clang-14 CXX=clang++-14 cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" -DCMAKE_C_FLAGS_RELEASE="-O1 -DNDEBUG" \
        -DMBC_SANITIZE=address,undefined -DMBC_WERROR=OFF -DMBC_BENCHMARKS=OFF >/dev/null
      cmake --build "$build" -j "$jobs"
      built=$(date +%s)
      run_ctest "$build" -LE 'long|timing'

      echo "test-sanitizers: asan+ubsan: build $((built - start)) s, tests $(($(date +%s) - built)) s"
      ;;
    tsan)
      build=$root/build-tsan
      start=$(date +%s)
      cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_CXX_FLAGS_RELEASE="-O1 -g -DNDEBUG" -DCMAKE_C_FLAGS_RELEASE="-O1 -g -DNDEBUG" \
        -DMBC_SANITIZE=thread -DMBC_WERROR=OFF -DMBC_BENCHMARKS=OFF >/dev/null
      cmake --build "$build" -j "$jobs" --target mbc-controller controller_service_test \
        mbc-sim mbc_sim_lcm_test lcm_responder sim_service_test
      built=$(date +%s)
      # mbc-sim's LCM receive thread and simulation thread (the mailbox),
      # against the test responder and in process over memq://
      # (SimServiceTest.Run*); the timing tests (the realtime clock's, the
      # wall-clock controller's) stay in the main suite.
      # SimServiceTest.RunOverMemq* and .RealtimeLoopStepsBelowItsReceiveThread
      # (a realtime run over memq://) are left out: LCM's memq:// queue is
      # guarded by GLib's GMutex, which locks with futexes that an
      # uninstrumented libglib hides from ThreadSanitizer, so a handoff
      # through it is reported as a race inside liblcm and glib (g_str_equal
      # on the channel name under LCM's own mutexes).
      run_ctest "$build" -R '^(ControllerServiceTest|MbcSimProcess|SimServiceTest)\.' -LE timing \
        -E '^SimServiceTest\.(RunOverMemq|RealtimeLoopStepsBelowItsReceiveThread)'
      echo "test-sanitizers: tsan: build $((built - start)) s, tests $(($(date +%s) - built)) s"
      ;;
    *)
      echo "usage: scripts/test-sanitizers.sh [asan|tsan]..." >&2
      exit 2
      ;;
  esac
done
