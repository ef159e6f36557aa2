#!/usr/bin/env bash
# Installs FlowCalib into a temporary prefix, builds the examples (a features plugin and a
# dataset plugin) against the installed CMake package, and has the installed flowcalib load
# them: the out-of-tree path. The dataset plugin, loaded by its path, indexes a tiny log.
set -euo pipefail
build_dir=$1 source_dir=$2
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
