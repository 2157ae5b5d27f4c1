#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the default job.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/build.sh"
echo "== mbc inspect model"
"$root/build/tools/mbc" inspect model
