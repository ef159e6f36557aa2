# What the shell tests share; sourced with the test's name: `source tests/lib.sh NAME`.
# Sets $work, a scratch folder removed at exit.
work=$(mktemp -d "/tmp/flowcalib-$1.XXXXXX")
trap 'rm -rf "$work"' EXIT

# tiny_experiment NAME SCENES SECONDS: a small synthetic icp + motion_geometry experiment of
# SCENES train and SCENES test scenes, on stdout; a caller appends its own sections.
tiny_experiment() {
  cat <<YAML
name: $1
run: {threads: 2}
dataset: {source: synthetic, train_scenes: $2, test_scenes: $2, seconds: $3}
sample: {frames: 3}
flow: {plugin: icp, params: {threads: 1}}
features: [{plugin: motion_cues}]
detector: {plugin: motion_geometry}
YAML
}
