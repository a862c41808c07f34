cmake_minimum_required(VERSION 3.20)
project(camproj VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Camera models and lens distortion with a CPU reference path and GPU compute kernels")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(CAMPROJ_WERROR "Treat compiler warnings as errors (CI builds with this on)" OFF)
option(CAMPROJ_SANITIZE "Build with -fsanitize=address,undefined,float-cast-overflow" OFF)
option(CAMPROJ_VULKAN "Build the Vulkan backend (needs Vulkan headers, glslang-tools, spirv-tools)" ON)
option(CAMPROJ_TEST_HOOKS "Compile the test hooks (CAMPROJ_TEST_* variables) into the library: the suites' comparisons of code paths and fault injection; off for a shipped build" OFF)
option(CAMPROJ_BUILD_TESTS "Build the Check test suites (needs check and OpenCV)" ON)
option(CAMPROJ_BUILD_TOOLS "Build the camproj tool and the benchmarks (needs OpenCV)" ON)
option(CAMPROJ_FUZZ "Build the libFuzzer targets only (needs clang; see the README, \"Fuzzing\")" OFF)
option(CAMPROJ_PYTHON "Build the Python module camproj where Python's headers are found (python3-dev)" ON)
option(CAMPROJ_GSTREAMER "Build the GStreamer plugin (camprojundistort) where GStreamer's headers are found" ON)
option(CAMPROJ_SANITIZE_THREAD
       "Build with -fsanitize=thread (needs clang and LLVM's OpenMP, whose Archer tool tells ThreadSanitizer about OpenMP's synchronisation)"
       OFF)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CAMPROJ_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wstrict-prototypes)
if(CAMPROJ_WERROR)
  list(APPEND CAMPROJ_WARNINGS -Werror)
endif()
if(CAMPROJ_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CAMPROJ_FUZZ needs clang (CC=clang-14 CXX=clang++-14)")
  endif()
  set(CAMPROJ_BUILD_TESTS OFF)
  set(CAMPROJ_BUILD_TOOLS OFF)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CAMPROJ_SANITIZE)
  # float-cast-overflow is outside GCC's "undefined" group: a double beyond int's range cast
  # to int (a region, a pixel index) is undefined behaviour too, and fails the run.
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

if(CAMPROJ_SANITIZE_THREAD)
  # GCC's libgomp synchronises in ways ThreadSanitizer cannot see; LLVM's libomp with its
  # Archer tool (OMP_TOOL_LIBRARIES=libarcher.so, set by the tests) makes them visible.
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "CAMPROJ_SANITIZE_THREAD needs clang (CC=clang-14 CXX=clang++-14)")
  endif()
  if(CAMPROJ_SANITIZE OR CAMPROJ_FUZZ)
    message(FATAL_ERROR "CAMPROJ_SANITIZE_THREAD cannot be combined with the other sanitizers")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
endif()

find_package(OpenMP REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)
# The Vulkan headers (libvulkan-dev), for the backend and the public camproj/vulkan.h; a
# build without the backend needs none.
if(CAMPROJ_VULKAN)
  find_path(VULKAN_HEADERS_DIR vulkan/vulkan.h REQUIRED)
endif()
# libyaml (libyaml-dev) reads calibration files.
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML REQUIRED IMPORTED_TARGET yaml-0.1)

add_subdirectory(src)

if(CAMPROJ_BUILD_TESTS OR CAMPROJ_BUILD_TOOLS)
  # ccalib (libopencv-contrib-dev) for cv::omnidir, the reference of Mei's model in the
  # tests and the benchmark.
  find_package(OpenCV REQUIRED COMPONENTS core calib3d imgproc imgcodecs ccalib)
endif()
# The smoke check needs nothing but the library, so that cross builds run it too (under
# CMAKE_CROSSCOMPILING_EMULATOR: tools/scripts/cross-aarch64.sh); it compares the CPU's
# paths through the test hooks.
enable_testing()
if(CAMPROJ_TEST_HOOKS)
  add_subdirectory(tests/cross)
endif()
if(CAMPROJ_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(CAMPROJ_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(CAMPROJ_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(CAMPROJ_PYTHON AND NOT CAMPROJ_FUZZ AND NOT CAMPROJ_SANITIZE_THREAD)
  add_subdirectory(python)
endif()
if(CAMPROJ_GSTREAMER AND NOT CAMPROJ_FUZZ AND NOT CAMPROJ_SANITIZE_THREAD)
  add_subdirectory(gst)
endif()

# ---- install: headers, libraries, CMake package and pkg-config file ----
install(DIRECTORY include/camproj DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS camproj camproj_static EXPORT camprojTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT camprojTargets NAMESPACE camproj:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/camproj)
configure_package_config_file(cmake/camprojConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/camprojConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/camproj)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/camprojConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/camprojConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/camprojConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/camproj)
# A relocatable pkg-config file: the prefix is found relative to the .pc file itself.
file(RELATIVE_PATH CAMPROJ_PC_TO_PREFIX ${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig ${CMAKE_INSTALL_PREFIX})
string(REGEX REPLACE "/$" "" CAMPROJ_PC_TO_PREFIX "${CAMPROJ_PC_TO_PREFIX}")
configure_file(cmake/camproj.pc.in ${CMAKE_CURRENT_BINARY_DIR}/camproj.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/camproj.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
