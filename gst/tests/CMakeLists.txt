# The element's suites: GstCheck's harness against the library's own undistorter
# (test_undistort.c), and pipelines run by gst-launch-1.0 under the leak tracer
# (check_pipelines.sh). GST_PLUGIN_PATH points at the build tree's plugin; the registry
# lives in the build tree, so that no user's registry is touched.
pkg_check_modules(GST_CHECK IMPORTED_TARGET gstreamer-check-1.0)
if(NOT GST_CHECK_FOUND)
  message(STATUS "camproj: gstreamer-check-1.0 not found: no GStreamer tests")
  return()
endif()
set(CAMPROJ_GST_TEST_ENV
  GST_PLUGIN_PATH=${CMAKE_BINARY_DIR}/gst
  GST_REGISTRY=${CMAKE_CURRENT_BINARY_DIR}/registry.bin
  GST_PLUGIN_SYSTEM_PATH_1_0=/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/gstreamer-1.0)
add_executable(test_gst_undistort test_undistort.c)
target_link_libraries(test_gst_undistort PRIVATE camproj_static PkgConfig::GST_CHECK PkgConfig::GST)
target_compile_options(test_gst_undistort PRIVATE -Wall -Wextra -Wno-unused-parameter
                       -Wno-missing-field-initializers $<$<BOOL:${CAMPROJ_WERROR}>:-Werror>)
add_dependencies(test_gst_undistort gstcamproj)
add_test(NAME gst_undistort COMMAND test_gst_undistort)
set_tests_properties(gst_undistort PROPERTIES ENVIRONMENT "${CAMPROJ_GST_TEST_ENV}"
                     LABELS "cpu;gstreamer" TIMEOUT 300)
