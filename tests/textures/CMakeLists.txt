# tests for textures/ (owned by the textures work)
cgpipe_add_test(test_textures
  test_cube.cpp
  test_sampler.cpp
  test_normalmap.cpp
  test_image_io.cpp
  normalizers_test.cpp
  test_sampler_fast.cpp
  test_sampler_inline.cpp
  test_lod_log2.cpp
)
target_link_libraries(test_textures PRIVATE cgpipe_textures)

# The CLI subcommands, compiled in directly (cgpipe_programs is another folder's library).
cgpipe_add_test(test_cmd_textures
  test_cmd_textures.cpp
  ${PROJECT_SOURCE_DIR}/programs/cmd_textures.cpp
)
target_link_libraries(test_cmd_textures PRIVATE cgpipe_textures CLI11::CLI11)
