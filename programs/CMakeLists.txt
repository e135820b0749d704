# programs/: the Chapter 8 programs, Cg helpers, scenes, and the cgpipe command line.
add_library(cgpipe_programs STATIC
  scenes.cpp        # built-in scenes, validation, animation
  geometry.cpp      # wall, room, torus patch, sphere, OBJ meshes, per-vertex tangents (§8.4)
  render.cpp        # scene -> program pair -> cgp::Pipeline instantiation; explain
  render_pairs_toolkit.cpp render_pairs_85.cpp  # the compiled program pairs, split so they
  render_pairs_other.cpp render_pairs_other2.cpp  # compile in parallel (programs/render_pairs.h)
  scene_json.cpp    # JSON scene files <-> Scene
  output.cpp        # PNG/EXR framebuffer and dump writing, index page
  limits.cpp        # memory estimate of a run, --max-memory
  cmd_textures.cpp  # `cgpipe normalmap | cubemap | sample`
  profile.cpp       # `cgpipe profile`: cube map vs math normalize, error against run time
  stability.cpp     # `cgpipe stability`: the numerical stability catalogue (issue #7) and its reports
  stability_vectors.cpp stability_surface.cpp stability_raster.cpp  # its case groups
)
add_library(cgpipe::programs ALIAS cgpipe_programs)
set_target_properties(cgpipe_programs PROPERTIES EXPORT_NAME programs)  # cgpipe::programs after find_package(cgpipe)
target_include_directories(cgpipe_programs PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/cgpipe>)
target_link_libraries(cgpipe_programs PUBLIC cgpipe_pipeline cgpipe_textures nlohmann_json::nlohmann_json
                      CLI11::CLI11 PRIVATE $<BUILD_INTERFACE:cgpipe_flags>)
install(TARGETS cgpipe_programs EXPORT cgpipeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cgpipe/programs
        FILES_MATCHING PATTERN "*.h")

add_executable(cgpipe main.cpp)
target_link_libraries(cgpipe PRIVATE cgpipe_programs $<BUILD_INTERFACE:cgpipe_flags>)
install(TARGETS cgpipe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
