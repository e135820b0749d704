# tests for programs/ (owned by the programs work)
#   test_programs_units   the Chapter 8 programs at single points (L = float and lanes), GLU matrices
#   test_programs_geometry wall, room, torus patch, sphere, OBJ reader, §8.4 tangents
#   test_programs_scenes  built-in scenes, validate(), animation frames
#   test_programs_render  scene renders: spec numbers, goldens (CGPIPE_UPDATE_GOLDEN=1 rewrites them),
#                         math vs cube map, explain(), determinism across threads and lane modes
cgpipe_add_test(test_programs_units test_units.cpp)
target_link_libraries(test_programs_units PRIVATE cgpipe_programs)
cgpipe_add_test(test_programs_geometry test_geometry.cpp)
target_link_libraries(test_programs_geometry PRIVATE cgpipe_programs)
cgpipe_add_test(test_programs_scenes test_scenes.cpp)
target_link_libraries(test_programs_scenes PRIVATE cgpipe_programs)
cgpipe_add_test(test_programs_render test_render.cpp)
target_link_libraries(test_programs_render PRIVATE cgpipe_programs)
target_compile_definitions(test_programs_render PRIVATE CGPIPE_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")

# ---- CLI tests (tests/programs/cli_*): the CLI engineer gives the lead the lines to add here ----
#   cgpipe_cli_tests      the real cgpipe binary: flags, scene files, bad inputs, outputs, Ctrl-C
cgpipe_add_test(cgpipe_cli_tests cli_test.cpp cli_scene_json_test.cpp)
target_link_libraries(cgpipe_cli_tests PRIVATE cgpipe_programs)
target_compile_definitions(cgpipe_cli_tests PRIVATE CGPIPE_BIN="$<TARGET_FILE:cgpipe>")
add_dependencies(cgpipe_cli_tests cgpipe)

#   test_programs_profile `cgpipe profile`: error figures, report files, HTML checked in headless Chromium
cgpipe_add_test(test_programs_profile profile_test.cpp)
target_link_libraries(test_programs_profile PRIVATE cgpipe_programs)
target_compile_definitions(test_programs_profile PRIVATE
  CGPIPE_COMPARE_PROFILES="${PROJECT_SOURCE_DIR}/bench/programs/compare_profiles.py")

#   test_programs_limits  the memory estimate of a run (--max-memory), byte sizes
cgpipe_add_test(test_programs_limits test_limits.cpp)
target_link_libraries(test_programs_limits PRIVATE cgpipe_programs)

#   test_programs_stability `cgpipe stability` (issue #7): the numerical stability catalogue — every case
#                         passes its written expectation — and the command's outputs and errors
cgpipe_add_test(test_programs_stability test_stability.cpp)
target_link_libraries(test_programs_stability PRIVATE cgpipe_programs)
target_compile_definitions(test_programs_stability PRIVATE CGPIPE_BIN="$<TARGET_FILE:cgpipe>")
add_dependencies(test_programs_stability cgpipe)
