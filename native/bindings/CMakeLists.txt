pybind11_add_module(_native module.cpp bind_motion.cpp bind_warp.cpp bind_dp.cpp bind_features.cpp
                    bind_skeleton.cpp bind_align.cpp bind_bvh.cpp bind_animation.cpp
                    bind_time_curve.cpp bind_transfer.cpp)
target_link_libraries(_native PRIVATE motion_align::core)
target_compile_options(_native PRIVATE ${MOTION_ALIGN_WARNINGS})
# The module lives inside the add-on package so that Blender and plain Python import it alike,
# unless a wheel build (scikit-build-core) installs it into the package itself.
if(SKBUILD)
  install(TARGETS _native LIBRARY DESTINATION motion_align)
else()
  set(MOTION_ALIGN_MODULE_DIR ${PROJECT_SOURCE_DIR}/addon/motion_align)
  set_target_properties(_native PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${MOTION_ALIGN_MODULE_DIR}
    LIBRARY_OUTPUT_DIRECTORY_RELEASE ${MOTION_ALIGN_MODULE_DIR}
    LIBRARY_OUTPUT_DIRECTORY_DEBUG ${MOTION_ALIGN_MODULE_DIR})
endif()
