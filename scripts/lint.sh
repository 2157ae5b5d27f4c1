#!/usr/bin/env bash
# clang-tidy-14 with the committed .clang-tidy over mbc's own sources (every
# translation unit of build/compile_commands.json outside the build tree and
# outside tests/, or with --tests those of tests/ too, or the files given),
# two at a time. Fails on any finding. It parses Eigen, Simbody and Ceres for
# every file, about 40 s of CPU each on this machine (58 files: about 20 min),
# so it is not part of scripts/test.sh; run it before a change lands.
#   scripts/lint.sh [--tests] [FILE...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${MBC_BUILD_DIR:-$root/build}
[[ -f $build/compile_commands.json ]] || bash "$root/scripts/build.sh"
tests=0
if [[ ${1:-} == --tests ]]; then
  tests=1
  shift
fi
if (($#)); then
  files=("$@")
else
  mapfile -t files < <(python3 - "$build/compile_commands.json" "$root" "$tests" <<'PY'
import json, sys
root = sys.argv[2] + "/"
tests = sys.argv[3] == "1"
seen = sorted({c["file"] for c in json.load(open(sys.argv[1]))
               if c["file"].startswith(root) and "/build" not in c["file"][len(root):]
               and (tests or not c["file"][len(root):].startswith("tests/"))})
print("\n".join(seen))
PY
)
fi
printf '%s\n' "${files[@]}" |
  xargs -P "$(nproc)" -n 1 clang-tidy-14 --quiet -p "$build" \
    --extra-arg=-Wno-unknown-warning-option
echo "lint: ${#files[@]} files, no findings"
