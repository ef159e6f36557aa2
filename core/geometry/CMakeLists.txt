# geometry: the plain types between the stages, rotations, rigid fits and registration, the
# KD-tree, the motion and ground cues, the axis frames.
flowcalib_add_library(geometry LAYERS util SOURCES
  src/types.cpp src/geometry.cpp src/rigid_registration.cpp src/kdtree.cpp src/motion_cues.cpp src/axis_frame.cpp)
# EIGEN_MALLOC_ALREADY_ALIGNED: Eigen allocates with plain malloc, as Debian's PCL frees
# what it gets (pipeline/src/ground_ransac.cpp says why; a sanitizer build needs it said).
target_compile_definitions(flowcalib_geometry PUBLIC EIGEN_MALLOC_ALREADY_ALIGNED=1)
target_link_libraries(flowcalib_geometry PUBLIC Eigen3::Eigen)
