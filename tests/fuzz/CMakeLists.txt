# libFuzzer targets (clang only: configure with -DCMAKE_CXX_COMPILER=clang++ -DCGPIPE_FUZZ=ON, or the
# `fuzz` preset). Each target reads one kind of untrusted input through the real code; the only
# outcome allowed for bad input is the documented error exception. Seed corpora live in corpus/;
# every crash ever found is kept there as a regression input (and as a unit test where it helps).
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "CGPIPE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
function(cgpipe_add_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE cgpipe_programs $<BUILD_INTERFACE:cgpipe_flags>)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_test(NAME ${name}_corpus
           COMMAND ${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
endfunction()
cgpipe_add_fuzzer(fuzz_scene_json fuzz_scene_json.cpp)
cgpipe_add_fuzzer(fuzz_obj fuzz_obj.cpp)
cgpipe_add_fuzzer(fuzz_image fuzz_image.cpp)
cgpipe_add_fuzzer(fuzz_normalmap fuzz_normalmap.cpp)
