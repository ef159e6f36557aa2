---
name: synthetic-os1_64
variant: default
run:
  threads: 0
  seed: 7
  cache: true
dataset:
  source: synthetic
  seed: 1
  train_scenes: 8
  val_scenes: 4
  test_scenes: 2
  seconds: 20.5
  max_speed: 14
  moving_objects: 4
  pedestrians: 4
  cyclists: 1
  max_grade: 0.04
  camber: 0.02
  body_tilt_deg_per_mps2: 0.08
  sensor: os1_64
  beams: 0
  elevations_deg:
    []
  rate_hz: 0
  azimuth_steps: 0
  max_range: 0
  mount:
    []
  range_noise: 0.02
  dropout: 0.02
  motion_distortion: true
sample:
  frames: 5
  keyframe_stride: 1
  short_intervals: skip
  max_test_samples: 0
preprocessing:
  min_range: 2
  max_range: 60
  ego_box:
    - -1.5
    - -1.2
    - -1
    - 4.3
    - 1.2
    - 2.5
  remove_boxes: true
  box_margin: 0.2
  ground: ransac_plane
  ground_threshold: 0.15
  ground_iterations: 200
  ground_max_tilt_deg: 10
  union_disk_radius: 40
  union_disk_z:
    - -1
    - 1
  union_sample_points: 250
  union_trials: 20
  union_plane_residual: 0.1
  union_cones: 8
  union_cone_min_points: 500
  union_cone_residual: 0.05
  union_cone_max_rise: 0.15
  union_cut: 0.3
  ground_cue_corridor:
    []
  voxel: 0.3
  min_points: 200
injection:
  mix:
    - 714
    - 112
    - 93
    - 117
    - 100
    - 109
    - 101
    - 321
  min_deg: 0.5
  max_deg: 5
  aligned_max_deg: 0.4
  exact_mix: false
  frame: vehicle
  magnitude: per_axis
flow:
  plugin: icp
  params:
    method: point_to_plane
    max_correspondence: 0.3
    coarse_correspondence: 2.5
    coarse_voxel: 1
    max_iterations: 30
    robust_kernel: 0.1
    normal_neighbours: 20
    source_voxel: 0
    threads: 1
    use_hint: true
features:
  - plugin: motion_cues
    params:
      min_translation: 0.2
      min_rotation_deg: 0.5
      fit_iterations: 4
detector:
  plugin: motion_geometry
  params:
    use_translation: true
    use_rotation_axis: true
    use_ground: true
    threshold_deg: 0.45
    observable_sigma_deg: 1
    model: ""
    refit_references: false
    calibrate: true
    noise_fit: gaussian
    cue_block: motion_cues
evaluation:
  calibration_bins: 10
  mode: drive
  plots:
    - png
    - svg
drive:
  aligned_max_deg: 0.4
  misaligned_min_deg: 0.5
  false_alarm: 0.01
  miss: 0.01
  tail_dof: 4
  evidence_weight: 1
  change_detector: glr
  change_deg: 0.5
  change_threshold: 20
  change_clip: 3
  change_min_keyframes: 4
  calibration: ""
