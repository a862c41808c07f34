find_package(PkgConfig REQUIRED)
pkg_check_modules(CHECK REQUIRED IMPORTED_TARGET check)

# The OpenCV reference shim: the only C++ (and the only OpenCV) in the test suite; with
# cv::omnidir (ccalib, found by the top level) for Mei's omnidirectional model.
add_library(camproj_opencv_shim STATIC opencv_shim.cpp)
target_include_directories(camproj_opencv_shim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(camproj_opencv_shim PUBLIC ${OpenCV_LIBS})
target_include_directories(camproj_opencv_shim SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

set(CAMPROJ_TEST_WARNINGS -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Wstrict-prototypes)
if(CAMPROJ_WERROR)
  list(APPEND CAMPROJ_TEST_WARNINGS -Werror)
endif()

# One Check suite per module, each its own CTest test.
set(CAMPROJ_TEST_SUITES homogeneous transform rotation pose camera distortion points context
  new_camera maps remap undistorter compact_maps calibration concurrency depth scene jacobians stereo
  wide_angle rig posed_images adversarial options color_accumulator)
foreach(suite ${CAMPROJ_TEST_SUITES})
  add_executable(test_${suite} test_${suite}.c)
  target_link_libraries(test_${suite} PRIVATE camproj PkgConfig::CHECK camproj_opencv_shim
                        Threads::Threads m)
  target_compile_options(test_${suite} PRIVATE ${CAMPROJ_TEST_WARNINGS})
  target_compile_definitions(test_${suite} PRIVATE
    CAMPROJ_PROJECT_VERSION="${PROJECT_VERSION}" _DEFAULT_SOURCE
    CAMPROJ_TEST_HAVE_VULKAN=$<BOOL:${CAMPROJ_VULKAN}>
    $<$<BOOL:${CAMPROJ_TEST_HOOKS}>:CAMPROJ_TEST_HOOKS=1>)
  if(CAMPROJ_SANITIZE)
    # The sanitizers make loops 3-5x slower: the suites that draw many random cases draw
    # fewer there (TEST_SANITIZED_SHARE, test_util.h); memory errors show on few as on many.
    target_compile_definitions(test_${suite} PRIVATE CAMPROJ_TEST_SANITIZED=1)
  endif()
  add_test(NAME ${suite} COMMAND test_${suite})
  # TEST_SKIP_EXIT (test_util.h): a suite that could not run a check reports a skip.
  set_tests_properties(${suite} PROPERTIES TIMEOUT 600 LABELS cpu SKIP_RETURN_CODE 77)
endforeach()
# Its reference computes the scores as the library does, to the bit: no fused multiply-adds.
set_source_files_properties(test_color_accumulator.c PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
# It checks the Vulkan backend's views too: tools/gpu-check.sh runs it with the gpu suites.
set_tests_properties(color_accumulator PROPERTIES LABELS "cpu;gpu")
# The longest CPU suites start early too (see the Vulkan suites' COST below).
set_tests_properties(maps PROPERTIES COST 20)
set_tests_properties(wide_angle jacobians concurrency points PROPERTIES COST 30)

# The Vulkan backend against the CPU reference, one suite per concern (vk_test_util.h holds
# what they share). Skips (77) only when no Vulkan device exists at all; CI sets
# CAMPROJ_TEST_REQUIRE_VULKAN=1 so that a skip is a failure there.
if(CAMPROJ_VULKAN)
  foreach(suite device models bulk depth images adversarial)
    add_executable(test_vulkan_${suite} test_vulkan_${suite}.c)
    target_link_libraries(test_vulkan_${suite} PRIVATE camproj PkgConfig::CHECK Threads::Threads m)
    target_include_directories(test_vulkan_${suite} SYSTEM PRIVATE ${VULKAN_HEADERS_DIR})
    target_compile_options(test_vulkan_${suite} PRIVATE ${CAMPROJ_TEST_WARNINGS})
    target_compile_definitions(test_vulkan_${suite} PRIVATE _DEFAULT_SOURCE
      $<$<BOOL:${CAMPROJ_TEST_HOOKS}>:CAMPROJ_TEST_HOOKS=1>)
    if(CAMPROJ_SANITIZE)
      # Inputs over 128 MiB are tested in the plain build; under the sanitizers the same
      # tiling runs on small images with a small tile cap (test_vulkan_images.c).
      target_compile_definitions(test_vulkan_${suite} PRIVATE CAMPROJ_TEST_SANITIZED=1)
    endif()
    add_test(NAME vulkan_${suite} COMMAND test_vulkan_${suite})
    # Mesa's drivers keep allocations alive at exit (CONVENTIONS.md: detect_leaks=0).
    set_tests_properties(vulkan_${suite} PROPERTIES TIMEOUT 900 LABELS gpu
      SKIP_RETURN_CODE 77 ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0:verify_asan_link_order=0")
  endforeach()
  # A fresh clone has no timings for ctest -j to order by, and would start the longest
  # suites last: their COST (seconds under the sanitizers, measured) starts them first.
  set_tests_properties(vulkan_bulk PROPERTIES COST 40)
  set_tests_properties(vulkan_models PROPERTIES COST 130)
  set_tests_properties(vulkan_depth PROPERTIES COST 90)
  set_tests_properties(vulkan_images PROPERTIES COST 115)
  set_tests_properties(vulkan_adversarial PROPERTIES COST 70)
  set_tests_properties(vulkan_device PROPERTIES COST 25)
  # The device suite with the driver hidden: auto must fall back, vulkan must fail clearly.
  add_test(NAME vulkan_fallback COMMAND test_vulkan_device fallback)
  set_tests_properties(vulkan_fallback PROPERTIES TIMEOUT 120 LABELS gpu
    ENVIRONMENT "VK_ICD_FILENAMES=/nonexistent/camproj-no-icd.json;VK_DRIVER_FILES=/nonexistent/camproj-no-icd.json;ASAN_OPTIONS=detect_leaks=0:verify_asan_link_order=0")
  # And without any loader at all.
  add_test(NAME vulkan_no_loader COMMAND test_vulkan_device fallback)
  set_tests_properties(vulkan_no_loader PROPERTIES TIMEOUT 120 LABELS gpu
    ENVIRONMENT "CAMPROJ_VULKAN_LOADER=/nonexistent/libvulkan.so.1;ASAN_OPTIONS=detect_leaks=0:verify_asan_link_order=0")
endif()

# Installation: install into a scratch prefix and build a consumer with find_package and
# with pkg-config, against the shared and the static library.
add_test(NAME install_consumer
  COMMAND ${CMAKE_COMMAND}
    -DCAMPROJ_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
    -DSCRATCH_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
    -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(install_consumer PROPERTIES TIMEOUT 600 LABELS install)

# The fuzz targets' regression corpus, replayed in every build.
add_subdirectory(fuzz)

# The camproj tool end to end, on opencv-doc's sample data.
set(CAMPROJ_SAMPLE_DATA /usr/share/doc/opencv-doc/examples/data CACHE PATH
    "opencv-doc's examples/data folder (chessboard photographs and their calibration)")
if(CAMPROJ_BUILD_TOOLS)
  add_subdirectory(cli)
endif()

# The documents' promises about the tree: the layout names every file, the environment
# table every variable the library reads, and no document speaks of issues or steps.
find_program(CAMPROJ_DOCS_PYTHON NAMES python3)
if(CAMPROJ_DOCS_PYTHON)
  add_test(NAME docs COMMAND ${CAMPROJ_DOCS_PYTHON}
           ${PROJECT_SOURCE_DIR}/tools/scripts/check-docs.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(docs PROPERTIES LABELS cpu TIMEOUT 60)
endif()
