# tests for pipeline/ (owned by the pipeline work)
cgpipe_add_test(cgpipe_pipeline_tests
  test_framebuffer.cpp
  test_raster.cpp
  test_clip.cpp
  test_pipeline.cpp)
target_link_libraries(cgpipe_pipeline_tests PRIVATE cgpipe_pipeline)
