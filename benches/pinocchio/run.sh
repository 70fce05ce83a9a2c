#!/usr/bin/env bash
# Times Pinocchio's RNEA and CRBA on flatarm's benchmark arms (n = 2 ... 64). See README.md.
#
#     bash benches/pinocchio/run.sh [--samples N] [--sample-ms MS]
#
# Environment:
#   PINOCCHIO_VENV          the virtual environment (default /tmp/pinocchio-venv), created if
#                           missing; pin, cmeel-eigen and PyYAML are installed into it from PyPI
#   PINOCCHIO_BUILD         where the parameter file and binaries go (default /tmp/pinocchio-bench)
#   PIN_VERSION             the pin wheel version (default 4.1.0, the one README.md reports)
#   CXX                     the C++ compiler (default g++)
#   CXXFLAGS                optimisation flags (default -O3 -march=native -DNDEBUG)
#   PINOCCHIO_BENCH_LIBRARY 1: also build and time a second binary that calls the explicit
#                           instantiations in the wheel's libpinocchio_default.so (compiled
#                           upstream) instead of compiling the algorithms from the headers
#
# Nothing is written inside the repository. Not run by CI. The compile takes about 1.5 min and
# 3 GB of memory per binary on the 2-core machine; the timing itself about a minute.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
venv="${PINOCCHIO_VENV:-/tmp/pinocchio-venv}"
build="${PINOCCHIO_BUILD:-/tmp/pinocchio-bench}"
pin_version="${PIN_VERSION:-4.1.0}"
cxx="${CXX:-g++}"
cxxflags="${CXXFLAGS:--O3 -march=native -DNDEBUG}"
robots=(
  "$repo/robots/2dof.yaml"
  "$repo/robots/4dof.yaml"
  "$repo/robots/3dof_vertical.yaml" # checked only (vertical: exercises gravity), not timed
  "$repo/benches/robots/8dof.yaml"
  "$repo/benches/robots/16dof.yaml"
  "$repo/benches/robots/32dof.yaml"
  "$repo/benches/robots/64dof.yaml"
)

die() { echo "run.sh: $*" >&2; exit 1; }

command -v python3 >/dev/null || die "python3 not found"
command -v "$cxx" >/dev/null || die "C++ compiler '$cxx' not found (set CXX)"
for r in "${robots[@]}"; do [[ -f "$r" ]] || die "robot file $r missing"; done

# 1. The virtual environment with Pinocchio's wheel (C++ headers and libraries via cmeel).
py="$venv/bin/python"
if [[ ! -x "$py" ]]; then
  echo "== creating $venv" >&2
  python3 -m venv "$venv" || die "python3 -m venv $venv failed (Debian: apt-get install python3-venv)"
fi
# cmeel-eigen: Eigen's headers, which the pin wheel needs for C++ use but does not depend on
# (only its build does); 3.4.1 is the version eigenpy's build requires.
want=("pin==$pin_version" "cmeel-eigen==3.4.1" "pyyaml")
if ! "$py" -c "
import importlib.metadata as m, sys
sys.exit(0 if m.version('pin') == '$pin_version' and m.version('cmeel-eigen') == '3.4.1'
         and m.version('pyyaml') else 1)" 2>/dev/null; then
  echo "== pip install ${want[*]} into $venv" >&2
  if ! "$py" -m pip install --disable-pip-version-check -q "${want[@]}"; then
    die "pip could not install ${want[*]}: is PyPI reachable from this machine (proxy, network)? \
Is pin $pin_version published for this Python ($("$py" -V 2>&1)) and platform? \
Try: $py -m pip install -v 'pin==$pin_version'"
  fi
fi
prefix="$("$py" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix"
[[ -d "$prefix" ]] || die "cmeel prefix $prefix not found after install"
[[ -f "$prefix/include/pinocchio/config.hpp" ]] || die "no Pinocchio headers under $prefix/include"
[[ -f "$prefix/include/eigen3/Eigen/Core" ]] || die "no Eigen headers under $prefix/include/eigen3"
pin_installed="$("$py" -c 'import importlib.metadata as m; print(m.version("pin"))')"

# 2. The parameter file and the reference results (and their check against docs/physics.md).
mkdir -p "$build"
echo "== parameters from the robot YAML files (checked against docs/physics.md):" >&2
"$py" "$here/gen_params.py" "$build/params.txt" "${robots[@]}" >&2

# 3. Compile. Header-only: the algorithms are compiled here with $cxxflags. The defines are those
# of the pinocchio::pinocchio_headers CMake target.
# -Wno-stringop-overread: with -march=native g++ 12 warns 50 times about Eigen's AVX-512 stores
# inlined into JointComposite, a joint type this model does not use.
cppflags=(-DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30
  -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12
  -Wno-stringop-overread)
includes=(-isystem "$prefix/include" -isystem "$prefix/include/eigen3")
compile() { # OUTPUT FLAGS...
  local out="$1"; shift
  echo "== $cxx -std=c++17 $* bench.cpp -o $out" >&2
  "$cxx" -std=c++17 "${cppflags[@]}" "${includes[@]}" "$here/bench.cpp" "$@" -o "$out" \
    || die "compiling bench.cpp failed"
}
# shellcheck disable=SC2086
compile "$build/bench" $cxxflags

if [[ "${PINOCCHIO_BENCH_LIBRARY:-0}" == 1 ]]; then
  # The wheel's shared library was built for generic x86-64: no -march=native here, so that
  # Eigen's alignment (and so Model and Data's layout) matches the library's.
  compile "$build/bench_lib" -O3 -DNDEBUG -DBENCH_USE_LIBRARY \
    -DPINOCCHIO_ENABLE_TEMPLATE_INSTANTIATION -DPINOCCHIO_WITH_COLLISION \
    -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" -lpinocchio_default
fi

# 4. Run.
echo "== uptime before timing: $(uptime)"
echo "== pin $pin_installed, $("$cxx" --version | head -n 1), flags: -std=c++17 $cxxflags"
"$build/bench" "$build/params.txt" "$@"
if [[ -x "$build/bench_lib" && "${PINOCCHIO_BENCH_LIBRARY:-0}" == 1 ]]; then
  echo
  echo "== the same through the wheel's libpinocchio_default.so (flags -O3 -DNDEBUG)"
  "$build/bench_lib" "$build/params.txt" "$@"
fi
echo "== uptime after timing: $(uptime)"
