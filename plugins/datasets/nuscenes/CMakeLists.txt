flowcalib_add_plugin(nuscenes SOURCES nuscenes_dataset.cpp nuscenes_splits.cpp nuscenes_plugin.cpp LIBS simdjson::simdjson)
