#!/usr/bin/env bash
# Installs the Debian packages rheosim builds and runs with, and only those that are missing,
# so it is cheap to call again. Needs root (or sudo) only when something is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libsystemc-dev        # SystemC 2.3.4 with TLM-2.0 (pkg-config name: systemc)
  libeigen3-dev         # linear algebra in tests and analysis
  nlohmann-json3-dev    # scenario files and reports
  libcli11-dev          # command line
  libgtest-dev googletest libbenchmark-dev
  libgmp-dev            # exact integers: the oracle of the fixed-point type's divide and root
  clang-format
  gnuplot-nox           # plots of design-space sweeps
  libxml2-dev           # tests read the JUnit XML of regression suites back
  clang-14 libclang-rt-14-dev python3  # the readers' libFuzzer harness (tests/fuzz) in CI
  verilator iverilog yosys  # the emitted RTL's lint, second simulator and synthesis counts
  gtkwave               # vcd2fst behind --fst; tests read FST back with fst2vcd
  python3-meshio        # tests read the .vtu frames with an independent reader
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: need root or sudo to install ${missing[*]}" >&2; exit 1; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
