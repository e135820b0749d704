# libFuzzer targets (clang only: the `fuzz` preset, or -DCMAKE_CXX_COMPILER=clang++ -DCGPIPE_FUZZ=ON
# -DCGPIPE_SANITIZE=address,undefined,fuzzer-no-link). Each target reads one kind of untrusted input
# through the real code; the only outcome allowed for bad input is the documented error exception.
# Seed corpora live in corpus/NAME (NAME = the target without "fuzz_"); every crash ever found is
# kept there as a regression input, and as a GoogleTest case in tests/programs or tests/textures.
# README.md says how to run them and what they found.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "CGPIPE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
# CTest `fuzz_NAME_corpus` replays the committed corpus once (-runs=0): a regression fails it.
function(cgpipe_add_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cgpipe_programs $<BUILD_INTERFACE:cgpipe_flags>)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  string(REGEX REPLACE "^fuzz_" "" corpus ${name})
  add_test(NAME ${name}_corpus
           COMMAND ${name} -runs=0 -rss_limit_mb=2048 -timeout=10 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${corpus})
  set_tests_properties(${name}_corpus PROPERTIES LABELS fuzz TIMEOUT 300)
endfunction()
cgpipe_add_fuzzer(fuzz_scene_json fuzz_scene_json.cpp)
cgpipe_add_fuzzer(fuzz_obj fuzz_obj.cpp)
cgpipe_add_fuzzer(fuzz_image fuzz_image.cpp)
cgpipe_add_fuzzer(fuzz_normalmap fuzz_normalmap.cpp)
cgpipe_add_fuzzer(fuzz_sample_csv fuzz_sample_csv.cpp)
