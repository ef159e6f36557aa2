#!/usr/bin/env bash
# Installs FlowCalib into a temporary prefix, builds the examples (a features plugin and a
# dataset plugin) against the installed CMake package, and has the installed flowcalib load
# them: the out-of-tree path. The dataset plugin, loaded by its path, indexes a tiny log.
set -euo pipefail
build_dir=$1 source_dir=$2 python=${3:-}  # the interpreter of the Python module, if the build has one
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
for example in mean_flow_plugin point_folder_dataset; do
  cmake -S "$source_dir/examples/$example" -B "$work/$example" -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
  cmake --build "$work/$example" >/dev/null
done
flowcalib=$work/prefix/bin/flowcalib
"$flowcalib" plugins | grep -q $'flow\ticp'  # the installed plugins
"$flowcalib" plugins | grep -q $'dataset\tnuscenes'
FLOWCALIB_PLUGIN_PATH="$work/mean_flow_plugin/lib/flowcalib/plugins" "$flowcalib" plugins describe mean_flow |
  grep -q "per_second (bool, default false)"
echo "installed flowcalib loads the out-of-tree plugin mean_flow"

dataset=$work/point_folder_dataset/lib/flowcalib/plugins/flowcalib_point_folder.so
"$flowcalib" plugins describe "$dataset" | grep -q "poses_format (string, default tum"
mkdir -p "$work/log/scans"
python3 - "$work/log" <<'PY'
import struct, sys
log = sys.argv[1]
with open(f"{log}/poses.txt", "w") as poses:
    for i in range(25):
        with open(f"{log}/scans/{i:06d}.bin", "wb") as f:
            f.write(struct.pack("<4f", 10.0, 0.0, -1.8, 1.0) * 8)
        poses.write(f"1 0 0 {0.5 * i} 0 1 0 0 0 0 1 0\n")
PY
cat > "$work/log/experiment.yaml" <<YAML
name: out_of_tree
dataset: {source: $dataset, folder: scans, poses: poses.txt, poses_format: kitti, keyframe_every: 5}
flow: {plugin: icp}
features: [{plugin: motion_cues}]
detector: {plugin: motion_geometry}
YAML
(cd "$work/log" && "$flowcalib" validate experiment.yaml) >"$work/validate.txt" 2>&1 || { cat "$work/validate.txt"; exit 1; }
grep -q "dataset point_folder: 1 scenes read" "$work/validate.txt" || { cat "$work/validate.txt"; exit 1; }
grep -q "test 1 (scans)" "$work/validate.txt" || { cat "$work/validate.txt"; exit 1; }
grep -q "KITTI poses carry no times" "$work/validate.txt" || { cat "$work/validate.txt"; exit 1; }
echo "installed flowcalib indexes a log through the out-of-tree dataset plugin point_folder"

# The shipped models are installed beside the command, and detect finds the one of the log's sensor there.
[ -f "$work/prefix/share/flowcalib/models/synthetic-hdl32e/default/model.fcm" ]
"$flowcalib" detect --log "$source_dir/tests/data/real/kitti-raw-straight" --out "$work/detect" >"$work/detect.txt" 2>&1 ||
  { cat "$work/detect.txt"; exit 1; }
grep -q "model: $work/prefix/share/flowcalib/models/synthetic-hdl64e/default (shipped: synthetic-hdl64e/default" "$work/detect.txt" ||
  { cat "$work/detect.txt"; exit 1; }
echo "installed flowcalib judges a real log folder with the model installed in share/flowcalib/models"

# The Python module under the prefix (where the interpreter's scheme puts site-packages there),
# its native part finding the installed libraries and plugins; the experiments and examples,
# the manual page and the bash completion in share/.
if [ -n "$python" ]; then
  module=$(find "$work/prefix" -path '*/flowcalib/__init__.py')
  [ -n "$module" ] || { echo "no Python module under the prefix"; exit 1; }
  version=$("$flowcalib" --version | awk '{ print $2 }')
  PYTHONPATH=$(dirname "$(dirname "$module")") "$python" -c 'import flowcalib, sys
assert flowcalib.__version__ == sys.argv[1], flowcalib.__version__
assert any(p["name"] == "icp" for p in flowcalib.plugins())' "$version"
  echo "the installed Python module (${module#"$work/prefix/"}) is flowcalib $version and finds the installed plugins"
fi
(cd "$work/prefix/share/flowcalib/experiments" && "$flowcalib" -q validate quickstart.yaml >/dev/null)
[ -f "$work/prefix/share/flowcalib/examples/mean_flow_plugin/CMakeLists.txt" ]
grep -q '^\.SS "flowcalib detect"' "$work/prefix/share/man/man1/flowcalib.1"
completes() {  # the words the completion offers for the command line "$@", the last one being typed
  bash -c 'source "$1"; shift; COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1)); _flowcalib; echo "${COMPREPLY[*]}"' _ \
    "$work/prefix/share/bash-completion/completions/flowcalib" "$@"
}
[ "$(completes flowcalib det)" = detect ] || { echo "completion of 'flowcalib det': $(completes flowcalib det)"; exit 1; }
[ "$(completes flowcalib -q detect --fail)" = --fail-on ] || { echo "completion of 'detect --fail': $(completes flowcalib -q detect --fail)"; exit 1; }
echo "installed: share/flowcalib/{experiments,examples,models}, the manual page and the bash completion"
