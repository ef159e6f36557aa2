flowcalib_add_plugin(nuscenes SOURCES table_rows.cpp nuscenes_dataset.cpp nuscenes_splits.cpp nuscenes_plugin.cpp LIBS simdjson::simdjson)
