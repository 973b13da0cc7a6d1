add_executable(motion_align_tests
  test_warp.cpp
  test_dp.cpp
  test_bvh.cpp
  test_align.cpp
  test_methods.cpp
  test_skeleton.cpp
  test_fuzz_corpus.cpp
  test_animation.cpp
  test_performers.cpp
  test_time_curve.cpp
  test_transfer.cpp)
target_link_libraries(motion_align_tests PRIVATE motion_align::core GTest::gtest GTest::gtest_main)
target_compile_options(motion_align_tests PRIVATE ${MOTION_ALIGN_WARNINGS})
target_compile_definitions(motion_align_tests PRIVATE
  MOTION_ALIGN_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
  MOTION_ALIGN_FUZZ_CORPUS="${PROJECT_SOURCE_DIR}/fuzz/corpus")
target_include_directories(motion_align_tests PRIVATE ${PROJECT_SOURCE_DIR}/fuzz
                                                    ${PROJECT_SOURCE_DIR}/native/src)
include(GoogleTest)
gtest_discover_tests(motion_align_tests)
