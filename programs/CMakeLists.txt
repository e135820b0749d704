# programs/: the Chapter 8 programs, Cg helpers, scenes, and the cgpipe command line.
add_library(cgpipe_programs STATIC
  scenes.cpp
)
add_library(cgpipe::programs ALIAS cgpipe_programs)
target_include_directories(cgpipe_programs PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/cgpipe>)
target_link_libraries(cgpipe_programs PUBLIC cgpipe_pipeline cgpipe_textures nlohmann_json::nlohmann_json
                      PRIVATE $<BUILD_INTERFACE:cgpipe_flags>)
install(TARGETS cgpipe_programs EXPORT cgpipeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cgpipe/programs
        FILES_MATCHING PATTERN "*.h")

add_executable(cgpipe main.cpp)
target_link_libraries(cgpipe PRIVATE cgpipe_programs CLI11::CLI11 $<BUILD_INTERFACE:cgpipe_flags>)
install(TARGETS cgpipe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
