add_library(motion_align_core STATIC
  src/motion.cpp
  src/warp.cpp
  src/features.cpp
  src/dp.cpp
  src/dp_kernel.cpp
  src/dp_sweep.cpp
  src/cross.cpp
  src/dp_windows.cpp
  src/options.cpp
  src/joint_pairs.cpp
  src/anchors.cpp
  src/coarse_to_fine.cpp
  src/align.cpp
  src/prepare.cpp
  src/solve.cpp
  src/grid_dp.cpp
  src/bvh.cpp
  src/keyframes.cpp
  src/names.cpp
  src/joint_sets.cpp
  src/map_names.cpp
  src/map_topology.cpp
  src/map_markers.cpp
  src/skeleton.cpp
  src/normalize.cpp
  src/animation.cpp
  src/time_curve.cpp
  src/performers.cpp
  src/transfer.cpp)
add_library(motion_align::core ALIAS motion_align_core)
target_include_directories(motion_align_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(motion_align_core PUBLIC Eigen3::Eigen Threads::Threads)
target_compile_options(motion_align_core PRIVATE ${MOTION_ALIGN_WARNINGS})
# The kernel's inner loop is built for several instruction sets (dp_sweep.cpp); none may fuse a
# multiply and an add, so that every CPU computes the same scores.
# Their vectors pass by value only between always-inline functions of one instruction set:
# GCC's note on the ABI of such arguments (-Wpsabi) does not apply.
set_source_files_properties(src/dp_sweep.cpp src/cross.cpp PROPERTIES COMPILE_OPTIONS
                            "-ffp-contract=off;-Wno-psabi")
