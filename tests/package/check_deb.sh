#!/usr/bin/env bash
# `cpack -G DEB` of the build: the package holds the command line, its libraries and plugins,
# the shipped models, experiments and examples, the manual page, the bash completion and the
# Python module, under the build's install prefix; its Depends name the libraries it links
# (dpkg-shlibdeps) and what it opens or imports; and unpacked, its flowcalib runs and finds
# its plugins. Usage: SCRIPT BUILD_DIR [PYTHON]
set -euo pipefail
build_dir=$1 python=${2:-}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "check_deb: $1" >&2; exit 1; }
(cd "$build_dir" && cpack -G DEB -B "$work" >"$work/cpack.txt" 2>&1) || { cat "$work/cpack.txt"; fail "cpack failed"; }
deb=$(ls "$work"/flowcalib_*.deb)
prefix=$(sed -n 's/^CMAKE_INSTALL_PREFIX:PATH=//p' "$build_dir/CMakeCache.txt")
dpkg-deb -c "$deb" | awk '{ print substr($6, 2) }' >"$work/files.txt"
for file in bin/flowcalib lib/flowcalib/plugins/flowcalib_icp.so lib/libflowcalib_runner.so \
            share/flowcalib/models/synthetic-hdl32e/default/model.fcm share/flowcalib/experiments/quickstart.yaml \
            share/flowcalib/examples/mean_flow_plugin/CMakeLists.txt share/man/man1/flowcalib.1 \
            share/bash-completion/completions/flowcalib lib/cmake/flowcalib/flowcalibConfig.cmake; do
  grep -qx "$prefix/$file" "$work/files.txt" || fail "no $prefix/$file in the package"
done
depends=$(dpkg-deb -f "$deb" Depends)
for package in libc6 libstdc++6 libyaml-cpp libpcl-common libcairo2 libopenblas0; do
  [[ $depends == *"$package"* ]] || fail "Depends lacks $package: $depends"
done
dpkg-deb -x "$deb" "$work/root"
"$work/root$prefix/bin/flowcalib" plugins | grep -q $'flow\ticp' || fail "the unpacked flowcalib finds no icp plugin"
if [ -n "$python" ]; then
  [[ $depends == *python3-numpy* ]] || fail "Depends lacks python3-numpy: $depends"
  module=$(grep '/flowcalib/__init__.py$' "$work/files.txt") || fail "no Python module in the package"
  PYTHONPATH=$(dirname "$(dirname "$work/root$module")") "$python" -c 'import flowcalib; assert flowcalib.plugins()' ||
    fail "the unpacked Python module does not load"
fi
echo "check_deb: $(basename "$deb"): $(wc -l <"$work/files.txt") entries under $prefix; Depends: $depends"
