#!/usr/bin/env bash
# afford's whole set-up, then one job:
#   ./setup.sh demo   install everything, then run `afford demo`
#   ./setup.sh test   install everything, then run every test: clang-format's check, the C++ suite
#                     under AddressSanitizer and UndefinedBehaviorSanitizer, the XML fuzzer and the
#                     CLI fuzzer for a bounded time each, and pytest (which also runs mypy and ruff, and builds the
#                     documentation site)
#   ./setup.sh docs   install everything, then build the documentation site into build/docs/html
# Run as root or a user with sudo, on Debian or Ubuntu. Running it again is cheap: installed system
# packages are skipped and the package is rebuilt only when its sources changed.
set -euo pipefail
cd "$(dirname "$0")"
job="${1:-}"
case "$job" in demo|test|docs) ;; *) echo "usage: $0 demo|test|docs" >&2; exit 2 ;; esac

as_root() { if [ "$(id -u)" -eq 0 ]; then "$@"; else sudo "$@"; fi; }

# --- system packages (apt), only those missing
# libembree-dev: the raybench anchor that afford bench scan builds beside afford's own caster
packages=(g++ pkg-config libode-dev libeigen3-dev libtinyxml2-dev libgtest-dev libembree-dev)
# chromium: the viewer tests open each 3-D view in a real headless browser and check its screenshot
[ "$job" = test ] && packages+=(cmake ninja-build clang libclang-rt-14-dev clang-format chromium)
python3 -c 'import ensurepip' 2>/dev/null || packages+=(python3-venv)
python3 -c 'import sysconfig, os, sys; sys.exit(not os.path.exists(os.path.join(sysconfig.get_paths()["include"], "Python.h")))' \
  2>/dev/null || packages+=(python3-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  as_root apt-get update -qq
  as_root env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
fi

# --- the package and its Python dependencies, in .venv, rebuilt only when the sources changed
[ -x .venv/bin/python ] || python3 -m venv .venv
extras="[viewer]"; [ "$job" = test ] && extras="[viewer,test]"; [ "$job" = docs ] && extras="[viewer,docs]"
stamp=".venv/.afford-installed${extras}"
digest=$(find pyproject.toml CMakeLists.txt cpp bindings python worlds -type f -not -name '*.pyc' -print0 \
         | sort -z | xargs -0 sha256sum | sha256sum | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$digest" ]; then
  echo "setup: building and installing afford${extras}"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q ".${extras}"
  echo "$digest" > "$stamp"
fi

if [ "$job" = demo ]; then
  exec .venv/bin/afford demo
fi

if [ "$job" = docs ]; then
  # Warnings are errors, as in the tests: a broken link or a malformed docstring fails the build.
  .venv/bin/python -m sphinx -W --keep-going -q -b html docs build/docs/html
  echo "setup: the documentation site is in build/docs/html (open build/docs/html/index.html)"
  exit 0
fi

# --- every test
export PATH="$PWD/.venv/bin:$PATH"
echo "== C++ formatting (clang-format, .clang-format)"
clang-format --dry-run --Werror cpp/include/afford/*.hpp cpp/src/*.hpp cpp/src/*.cpp bindings/*.cpp bindings/*.hpp \
  tests/cpp/*.cpp tests/fuzz/*.cpp

echo "== C++ tests under AddressSanitizer + UndefinedBehaviorSanitizer"
CC=clang CXX=clang++ cmake -S . -B build/sanitize -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DAFFORD_BUILD_TESTS=ON -DAFFORD_SANITIZE=ON -DAFFORD_FUZZ=ON >/dev/null
cmake --build build/sanitize
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
  ctest --test-dir build/sanitize --output-on-failure

echo "== XML loader fuzzing (${AFFORD_FUZZ_SECONDS:-30} s)"
mkdir -p build/fuzz/corpus build/fuzz/findings
if ! build/sanitize/tests/fuzz/world_xml_fuzzer -max_total_time="${AFFORD_FUZZ_SECONDS:-30}" -max_len=4096 \
     -print_final_stats=1 -artifact_prefix=build/fuzz/findings/ \
     build/fuzz/corpus worlds worlds/library tests/fuzz/regressions > build/fuzz/log.txt 2>&1; then
  tail -40 build/fuzz/log.txt
  echo "fuzzing found a crash: copy build/fuzz/findings/* into tests/fuzz/regressions/ and fix it" >&2
  exit 1
fi
grep -E "^stat::number_of_executed_units|^Done" build/fuzz/log.txt || true

echo "== CLI fuzzing (the corpus, then ${AFFORD_CLI_FUZZ_SECONDS:-60} s of drawn argument vectors)"
.venv/bin/python tests/fuzz/cli_fuzz.py --seconds "${AFFORD_CLI_FUZZ_SECONDS:-60}"

echo "== Python tests"
set +e
.venv/bin/python -m pytest -q
code=$?
set -e
exit "$code"
