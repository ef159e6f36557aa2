find_package(Ceres 2.1 REQUIRED)
flowcalib_add_plugin(ceres_rigid SOURCES ceres_rigid_flow.cpp LIBS Ceres::ceres)
