cmake_minimum_required(VERSION 3.25)
project(cgpipe VERSION 0.1.0 LANGUAGES CXX)

# ---- Options (one build; options, not forks) --------------------------------
option(CGPIPE_NATIVE   "Build for the instruction set of the building machine (-march=native)" ON)
option(CGPIPE_PORTABLE "Build for a portable x86-64 baseline (x86-64-v2); overrides CGPIPE_NATIVE" OFF)
set(CGPIPE_SANITIZE "" CACHE STRING "Sanitizers: '', 'address,undefined' or 'thread'")
option(CGPIPE_WERROR   "Treat warnings as errors" ON)
option(CGPIPE_TESTS    "Build the GoogleTest suites" ON)
option(CGPIPE_BENCH    "Build the Google Benchmark programs" ON)
option(CGPIPE_FUZZ     "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
option(CGPIPE_IMAGE_IO "Read and write image files through OpenImageIO (OFF: every image file is an error)" ON)
option(CGPIPE_STATIC   "Link executables statically (for a machine without the shared libraries; needs CGPIPE_IMAGE_IO=OFF)" OFF)
if(CGPIPE_STATIC AND CGPIPE_IMAGE_IO)
  message(FATAL_ERROR "CGPIPE_STATIC needs CGPIPE_IMAGE_IO=OFF (Debian ships OpenImageIO as a shared library only)")
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

include(GNUInstallDirs)
# Compiler flags shared by every cgpipe target, through the interface target cgpipe_flags.
add_library(cgpipe_flags INTERFACE)
add_library(cgpipe::flags ALIAS cgpipe_flags)
target_compile_options(cgpipe_flags INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
  # Bit-identical results between the scalar reference lanes and the SIMD lanes need
  # every multiply and add rounded on its own: no fused multiply-add contraction.
  -ffp-contract=off)
if(CGPIPE_WERROR)
  target_compile_options(cgpipe_flags INTERFACE -Werror)
endif()
if(CGPIPE_PORTABLE)
  target_compile_options(cgpipe_flags INTERFACE -march=x86-64-v2 -mtune=generic)
elseif(CGPIPE_NATIVE)
  target_compile_options(cgpipe_flags INTERFACE -march=native)
endif()
# libstdc++'s <experimental/simd> is not right under Clang for the AVX-512 mask ABI: with Clang 14
# and libstdc++ 12, `where(mask, v) = x` on 16-lane AVX-512 masks leaves v as it was (newer pairs
# stop at a static_assert in simd_x86.h). GCC is fine. Clang builds (the fuzz preset) therefore stop
# at AVX2, whose paths give the same bits; the fuzz target sample_csv checks them against the
# scalar reference.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND NOT CGPIPE_PORTABLE)
  target_compile_options(cgpipe_flags INTERFACE -mno-avx512f)
endif()
if(CGPIPE_SANITIZE)
  target_compile_options(cgpipe_flags INTERFACE -fsanitize=${CGPIPE_SANITIZE} -fno-omit-frame-pointer
                         -fno-sanitize-recover=all)
  target_link_options(cgpipe_flags INTERFACE -fsanitize=${CGPIPE_SANITIZE})
endif()

# ---- Dependencies (installed by ./install-deps.sh) ---------------------------
find_package(Threads REQUIRED)
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
# Debian's OpenImageIOConfig.cmake points at OpenCV's include dir; pkg-config works.
if(CGPIPE_IMAGE_IO)
  pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
endif()
if(CGPIPE_STATIC)
  target_link_options(cgpipe_flags INTERFACE -static)
endif()
if(CGPIPE_FUZZ)  # the conventional macro of fuzz builds (textures/image_io.cpp keeps stderr open)
  target_compile_definitions(cgpipe_flags INTERFACE FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
endif()

add_subdirectory(pipeline)
add_subdirectory(textures)
add_subdirectory(programs)

if(CGPIPE_TESTS OR CGPIPE_FUZZ)
  enable_testing()
endif()
if(CGPIPE_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(CGPIPE_FUZZ)
  add_subdirectory(tests/fuzz)  # independent of CGPIPE_TESTS: the fuzz preset builds only these
endif()
if(CGPIPE_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# ---- Install: binary, headers and a CMake package ----------------------------
include(CMakePackageConfigHelpers)
install(EXPORT cgpipeTargets NAMESPACE cgpipe:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cgpipe)
# The package's config file: find the dependencies the static libraries need, then the targets.
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/cgpipeConfig.cmake.in [=[
@PACKAGE_INIT@
include(CMakeFindDependencyMacro)
find_dependency(Threads)
find_dependency(glm CONFIG)
find_dependency(nlohmann_json CONFIG)
find_dependency(CLI11 CONFIG)
find_dependency(PkgConfig)
if(@CGPIPE_IMAGE_IO@)
  pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
endif()
include("${CMAKE_CURRENT_LIST_DIR}/cgpipeTargets.cmake")
check_required_components(cgpipe)
]=])
configure_package_config_file(${CMAKE_CURRENT_BINARY_DIR}/cgpipeConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/cgpipeConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cgpipe)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cgpipeConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cgpipeConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/cgpipeConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cgpipe)
