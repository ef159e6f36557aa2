# data: the Dataset interface and its helpers, the synthetic world, the nuScenes writer, point
# files and pose files: what every dataset plugin and the tests build on.
flowcalib_add_library(data LAYERS geometry config SOURCES
  src/dataset.cpp src/synthetic_scene.cpp src/synthetic_lidar.cpp src/synthetic_sensors.cpp src/synthetic_dataset.cpp
  src/point_files.cpp src/pose_files.cpp src/pcd_file.cpp src/nuscenes_writer.cpp src/log_folder.cpp src/sensor_identity.cpp)
target_link_libraries(flowcalib_data PRIVATE nlohmann_json::nlohmann_json)
