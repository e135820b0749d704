# Google Benchmark programs: micro-benches per library and scene benches. Speed goals live here,
# never in timed unit tests.
function(cgpipe_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE benchmark::benchmark $<BUILD_INTERFACE:cgpipe_flags>)
endfunction()
add_subdirectory(pipeline)
add_subdirectory(textures)
add_subdirectory(programs)
add_subdirectory(llvmpipe)   # cgpipe side by side with Mesa llvmpipe (needs libosmesa6-dev)
