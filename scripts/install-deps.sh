#!/usr/bin/env bash
# Installs the Debian 12 packages and the PyPI packages (in a virtual
# environment of its own) that mbc builds, tests and runs with.
# Idempotent: when every package is present it only checks and returns.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # scripts/fuzz.sh: libFuzzer and the sanitizer runtimes of clang, and
  # llvm-symbolizer for the stack traces of its reports
  clang-14 libclang-rt-14-dev llvm-14
  # scripts/check-format.sh (run by scripts/test.sh) and scripts/lint.sh
  clang-format-14 clang-tidy-14
  # libraries
  libeigen3-dev
  liblcm-dev liblcm-bin liblcm-java libglib2.0-dev
  default-jdk-headless libjchart2d-java
  libsimbody-dev
  liburdfdom-dev libtinyxml-dev libconsole-bridge-dev
  libceres-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev zlib1g-dev
  # private network namespaces for the LCM bus
  iproute2 util-linux procps
  # mbc run --snapshots: Simbody's visualizer on a virtual screen
  xvfb x11-apps imagemagick libgl1-mesa-dri
  # mbc monitor (terminal view) and its test in a terminal multiplexer
  libncurses-dev tmux
  # mbc plot; the virtual environment of PyPI packages below
  python3 python3-matplotlib python3-venv
  # scripts/benchmarks.sh: instruction counts, machine facts, envelope shards
  valgrind parallel
)

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]} > 0)); then
  if [[ $(id -u) -ne 0 ]]; then
    echo "install-deps: missing packages: ${missing[*]}" >&2
    echo "install-deps: run as root (or: sudo apt-get install --no-install-recommends ${missing[*]})" >&2
    exit 1
  fi
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# PyPI packages, in a virtual environment of mbc's own outside the checkout
# (MBC_VENV, default /var/cache/mbc/venv) on Debian's python3 with its
# system packages (numpy, matplotlib) visible. Pinned; the check is one
# interpreter start when all are present.
#   lcm: the Python reader of LCM logs (docs/tools.md, "Logs in Python")
#   example-robot-data: public humanoid URDFs (TALOS, Unitree G1) that
#     config/robots/talos.yaml and g1.yaml use (docs/model.md); its data only,
#     without its build-time dependencies (--no-deps)
venv=${MBC_VENV:-/var/cache/mbc/venv}
pypi=(lcm==1.5.3 example-robot-data==6.0.0)
if ! "$venv/bin/python3" - "${pypi[@]}" 2>/dev/null <<'PY'
import sys
from importlib.metadata import version
sys.exit(any(version(n) != v for n, v in (a.split("==") for a in sys.argv[1:])))
PY
then
  echo "install-deps: PyPI packages ${pypi[*]} into $venv"
  mkdir -p "$(dirname "$venv")"
  /usr/bin/python3 -m venv --system-site-packages "$venv"
  "$venv/bin/python3" -m pip install -q --disable-pip-version-check --no-deps "${pypi[@]}"
fi
