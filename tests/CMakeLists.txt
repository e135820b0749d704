# GoogleTest suites, one folder per library; each registers its tests with CTest through
# cgpipe_add_test(). Test data (golden images, bad inputs) lives beside the suites.
include(GoogleTest)
# Each test is labelled with its folder (pipeline, textures, programs): `ctest -L pipeline`.
function(cgpipe_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest GTest::gtest_main $<BUILD_INTERFACE:cgpipe_flags>)
  target_compile_definitions(${name} PRIVATE CGPIPE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                             CGPIPE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  get_filename_component(folder ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${folder})
endfunction()
add_subdirectory(pipeline)
add_subdirectory(textures)
add_subdirectory(programs)
# tests/fuzz (libFuzzer targets) is added by the top-level CMakeLists.txt when CGPIPE_FUZZ is on.
