# util: the thread pool, atomic file writes, scratch folders, errors, interruption, seeded random numbers, message words.
flowcalib_add_library(util SOURCES src/atomic_file.cpp src/interrupt.cpp src/scratch_dir.cpp src/text.cpp src/thread_pool.cpp)
target_link_libraries(flowcalib_util PUBLIC Threads::Threads)
