# cgpipe_vs_llvmpipe: the Chapter 8 scenes through cgpipe and Mesa's llvmpipe/softpipe (OSMesa).
# Needs libosmesa6-dev (install-deps.sh); skipped with a message when OSMesa is not found.
find_package(PkgConfig REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)

# cgpipe_threads: cgpipe's thread scaling on the same scenes and frame loop; no OSMesa, no
# OpenImageIO, so the `static` preset can build it for another machine.
add_executable(cgpipe_threads cgpipe_threads.cpp cgpipe_side.cpp)
target_link_libraries(cgpipe_threads PRIVATE cgpipe_programs nlohmann_json::nlohmann_json CLI11::CLI11
                      $<BUILD_INTERFACE:cgpipe_flags>)

pkg_check_modules(OSMESA IMPORTED_TARGET osmesa)
if(NOT OSMESA_FOUND)
  message(STATUS "bench/llvmpipe: OSMesa not found (apt-get install libosmesa6-dev); cgpipe_vs_llvmpipe not built")
  return()
endif()
add_executable(cgpipe_vs_llvmpipe
  cgpipe_vs_llvmpipe.cpp  # parent/child processes, timing, tables
  cgpipe_side.cpp         # scene preparation for both renderers, the direct cgpipe draw loop
  gl_reference.cpp        # OSMesa context and the GLSL ports of the Cg programs
  image_compare.cpp       # coverage masks and colour differences
)
target_link_libraries(cgpipe_vs_llvmpipe PRIVATE cgpipe_programs PkgConfig::OSMESA nlohmann_json::nlohmann_json
                      CLI11::CLI11 $<BUILD_INTERFACE:cgpipe_flags>)
target_compile_features(cgpipe_vs_llvmpipe PRIVATE cxx_std_20)
