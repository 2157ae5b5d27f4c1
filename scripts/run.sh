#!/usr/bin/env bash
# The main job: installs what is missing, builds, and runs the default
# scenario (config/scenarios/forward-push.yaml) end to end over LCM on a
# private bus, then prints the outcome. Extra arguments go to `mbc run`.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/build.sh"
exec "$root/build/tools/mbc" run "$root/config/scenarios/forward-push.yaml" \
  --out "$root/runs/forward-push" --plot "$@"
