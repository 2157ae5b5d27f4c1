#!/usr/bin/env bash
# The long version of record_test: a 1 kHz publisher of MBC_STATE and
# MBC_COMMAND for SECONDS (default 60) on a private bus, recorded by
# `mbc record`, then the per-channel count of lost messages. Not part of ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
MBC_RECORD_TEST_S=$seconds build/tests/tools/record_test --gtest_filter='Record.OneKilohertzWithoutLoss'
