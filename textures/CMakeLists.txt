# textures/: texture storage, samplers, normalization cube maps, normal maps, image I/O.
# OpenImageIO is linked PRIVATE: it is used only inside this folder (image_io.cpp).
add_library(cgpipe_textures STATIC
  texture.cpp
  sampler.cpp
  normcube.cpp
  normalmap.cpp
  image_io.cpp
  normalizers.cpp   # math stand-ins for the cube map (normalization profiler)
)
add_library(cgpipe::textures ALIAS cgpipe_textures)
set_target_properties(cgpipe_textures PROPERTIES EXPORT_NAME textures)  # cgpipe::textures after find_package(cgpipe)
target_include_directories(cgpipe_textures PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/cgpipe>)
target_link_libraries(cgpipe_textures PUBLIC cgpipe_pipeline PRIVATE $<BUILD_INTERFACE:cgpipe_flags>)
if(CGPIPE_IMAGE_IO)
  target_link_libraries(cgpipe_textures PRIVATE PkgConfig::OIIO)
else()
  set_source_files_properties(image_io.cpp PROPERTIES COMPILE_DEFINITIONS CGPIPE_HAVE_OIIO=0)
endif()
install(TARGETS cgpipe_textures EXPORT cgpipeTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cgpipe/textures
        FILES_MATCHING PATTERN "*.h")
