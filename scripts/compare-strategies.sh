#!/usr/bin/env bash
# The strategy comparison of docs/results.md: the push-recovery envelope of
# each controller variant on each ground, by `mbc envelope` (lockstep, so the
# numbers repeat on a rerun), then one polar plot per ground and a table.
#
# usage: scripts/compare-strategies.sh [--out DIR] [--directions N] [--tolerance NS] [--jobs J] [--resume]
# --resume keeps the envelopes already in DIR. The envelope's trials run
# in-process (`mbc run --in-process`, no bus or namespace needed).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=runs/compare
directions=8
tolerance=1.0
jobs=$(nproc 2>/dev/null || echo 2)
resume=0
python=/usr/bin/python3   # Debian's, with matplotlib (scripts/install-deps.sh)
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out=$2; shift 2 ;;
    --directions) directions=$2; shift 2 ;;
    --tolerance) tolerance=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --resume) resume=1; shift ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) echo "compare-strategies: unknown option $1" >&2; exit 2 ;;
  esac
done
mbc="$root/build/tools/mbc"
[ -x "$mbc" ] || { echo "compare-strategies: build first (scripts/build.sh)" >&2; exit 2; }
mkdir -p "$out"

# Grounds: the base scenarios (their pushes are replaced by the envelope's).
grounds=(flat friction moving-plates)
declare -A ground_file
ground_file[flat]="$root/config/scenarios/forward-push.yaml"
ground_file[moving-plates]="$root/config/scenarios/moving-plates.yaml"
# Flat, still ground with mu 0.8 under the left foot and 0.3 under the right.
sed -e 's/^name: .*/name: different-friction/' "$root/config/scenarios/forward-push.yaml" \
  | grep -v '^plates:' > "$out/different-friction.yaml"
cat >> "$out/different-friction.yaml" <<'YAML'
plates:
  left:  {roll_deg: 0, pitch_deg: 0, friction: 0.8}
  right: {roll_deg: 0, pitch_deg: 0, friction: 0.3}
YAML
ground_file[friction]="$out/different-friction.yaml"

# Variants: NAME MODE STRATEGY
variants=(
  "linear balance linear_priority"
  "blend-0.5 balance 0.5"
  "angular balance angular_priority"
  "net-wrench net_wrench linear_priority"
  "joint-pd joint_pd linear_priority"
)
for g in "${grounds[@]}"; do
  plots=()
  for v in "${variants[@]}"; do
    read -r name mode strategy <<<"$v"
    dir="$out/$g/$name"
    mkdir -p "$out/$g"
    plots+=("$dir/envelope.json=$name")
    if [ "$resume" = 1 ] && [ -f "$dir/envelope.json" ]; then
      echo "compare-strategies: $g / $name kept" >&2
      continue
    fi
    echo "compare-strategies: $g / $name" >&2
    start=$(date +%s)
    "$mbc" envelope "${ground_file[$g]}" --out "$dir" --directions "$directions" \
      --tolerance "$tolerance" --jobs "$jobs" --mode "$mode" --strategy "$strategy" \
      --no-plot --quiet > "$dir.txt"
    echo "compare-strategies: $g / $name done in $(( $(date +%s) - start )) s" >&2
  done
  "$python" "$root/tools/plot/mbc_envelope_plot.py" "$out/$g.png" "${plots[@]}"
done

# The table: smallest, forward and mean bound of each variant on each ground.
"$python" - "$out" "${grounds[@]}" <<'PY'
import json, sys, os
out, grounds = sys.argv[1], sys.argv[2:]
names = ["linear", "blend-0.5", "angular", "net-wrench", "joint-pd"]
print("| ground | variant | forward [N s] | backward [N s] | left [N s] | min [N s] | mean [N s] |")
print("|---|---|---|---|---|---|---|")
for g in grounds:
    for n in names:
        env = json.load(open(os.path.join(out, g, n, "envelope.json")))
        d = env["directions"]
        by = {round(x["angle_deg"]): x["impulse_ns"] for x in d}
        imp = [x["impulse_ns"] for x in d]
        print(f"| {g} | {n} | {by.get(0, float('nan')):.1f} | {by.get(180, float('nan')):.1f} | "
              f"{by.get(90, float('nan')):.1f} | {min(imp):.1f} | {sum(imp) / len(imp):.1f} |")
PY
