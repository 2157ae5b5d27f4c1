#!/usr/bin/env bash
# Installs what is missing, builds, checks the formatting
# (scripts/check-format.sh), and runs the whole test suite: the main
# ctest suite (Release), then the same suite under AddressSanitizer and
# UndefinedBehaviorSanitizer and the controller service under
# ThreadSanitizer (scripts/test-sanitizers.sh), then every fuzz target for a
# short fixed time (scripts/fuzz.sh). Arguments go to the main ctest run
# (e.g. -R Scenario), and then only that run is made.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
t0=$(date +%s)
bash "$root/scripts/build.sh"
bash "$root/scripts/check-format.sh"
(cd "$root/build" && ctest --output-on-failure --timeout 600 -j 2 "$@")
(($#)) && exit 0
t1=$(date +%s)
bash "$root/scripts/test-sanitizers.sh"
t2=$(date +%s)
bash "$root/scripts/fuzz.sh" all --time "${MBC_FUZZ_SECONDS:-15}"
t3=$(date +%s)
echo "test.sh: main suite $((t1 - t0)) s, sanitizers $((t2 - t1)) s, fuzzing $((t3 - t2)) s, total $((t3 - t0)) s"
