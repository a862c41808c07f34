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
  GST_PLUGIN_SYSTEM_PATH_1_0=/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/gstreamer-1.0
  GST_REGISTRY_FORK=no)
add_executable(test_gst_undistort test_undistort.c)
target_link_libraries(test_gst_undistort PRIVATE camproj_static PkgConfig::GST_CHECK PkgConfig::GST)
target_compile_options(test_gst_undistort PRIVATE -Wall -Wextra -Wno-unused-parameter
                       -Wno-missing-field-initializers $<$<BOOL:${CAMPROJ_WERROR}>:-Werror>)
add_dependencies(test_gst_undistort gstcamproj)
add_test(NAME gst_undistort COMMAND test_gst_undistort)
set_tests_properties(gst_undistort PROPERTIES ENVIRONMENT "${CAMPROJ_GST_TEST_ENV}"
                     LABELS "cpu;gstreamer" TIMEOUT 300)

# The pipelines (gst/tests/test_pipelines.py): pytest with Debian's python3, the Python
# module of this build as the reference, cv2, and gst-launch-1.0.
if(TARGET camproj_python)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter)
  set(CAMPROJ_GST_PYTHON_ENV ${CAMPROJ_GST_TEST_ENV}
      PYTHONPATH=${CMAKE_BINARY_DIR}/python PYTHONDONTWRITEBYTECODE=1
      CAMPROJ_SOURCE_DIR=${PROJECT_SOURCE_DIR})
  if(CAMPROJ_SANITIZE)
    # As the Python suite: ASan's runtime first in the uninstrumented interpreter and
    # gst-launch-1.0, whose objects at exit are not the plugin's leaks.
    execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE CAMPROJ_GST_LIBASAN OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND CAMPROJ_GST_PYTHON_ENV LD_PRELOAD=${CAMPROJ_GST_LIBASAN}
         ASAN_OPTIONS=detect_leaks=0:verify_asan_link_order=0)
  endif()
  add_test(NAME gst_pipelines
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/python/tests/run_pytest.py
                   ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(gst_pipelines PROPERTIES ENVIRONMENT "${CAMPROJ_GST_PYTHON_ENV}"
                       SKIP_RETURN_CODE 77 LABELS "cpu;gstreamer" TIMEOUT 600 COST 20)
endif()
