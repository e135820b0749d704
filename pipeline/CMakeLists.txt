# pipeline/: the rasterizer. Owned by the pipeline work; sources listed explicitly.
add_library(cgpipe_pipeline STATIC
  framebuffer.cpp
)
add_library(cgpipe::pipeline ALIAS cgpipe_pipeline)
set_target_properties(cgpipe_pipeline PROPERTIES EXPORT_NAME pipeline)  # cgpipe::pipeline after find_package(cgpipe)
target_include_directories(cgpipe_pipeline PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/cgpipe>)
target_link_libraries(cgpipe_pipeline PUBLIC Threads::Threads PRIVATE $<BUILD_INTERFACE:cgpipe_flags>)
# Consumers instantiate the pipeline templates: they need the same floating-point contract.
target_compile_options(cgpipe_pipeline PUBLIC -ffp-contract=off)
install(TARGETS cgpipe_pipeline EXPORT cgpipeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cgpipe/pipeline
        FILES_MATCHING PATTERN "*.h")
