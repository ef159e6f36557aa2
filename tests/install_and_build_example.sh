#!/usr/bin/env bash
# Installs FlowCalib into a temporary prefix, builds examples/mean_flow_plugin against the
# installed CMake package, and has the installed flowcalib load it: the out-of-tree path.
set -euo pipefail
build_dir=$1 source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
cmake -S "$source_dir/examples/mean_flow_plugin" -B "$work/example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/example" >/dev/null
"$work/prefix/bin/flowcalib" plugins | grep -q $'flow\ticp'  # the installed plugins
FLOWCALIB_PLUGIN_PATH="$work/example/lib/flowcalib/plugins" "$work/prefix/bin/flowcalib" plugins describe mean_flow |
  grep -q "per_second (bool, default false)"
echo "installed flowcalib loads the out-of-tree plugin mean_flow"
