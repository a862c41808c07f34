# The Python suite: pytest over python/tests with the module from the build tree, against
# Debian's python3-opencv and python3-numpy. Where pytest, numpy or cv2 cannot be imported
# the test reports a skip (77), which tools/run-tests.sh turns into a failure in CI.
set(CAMPROJ_PYTHON_TEST_ENV
  PYTHONPATH=${CMAKE_BINARY_DIR}/python
  PYTHONDONTWRITEBYTECODE=1
  CAMPROJ_SOURCE_DIR=${PROJECT_SOURCE_DIR})
if(CAMPROJ_SANITIZE)
  # The interpreter is not instrumented: AddressSanitizer's runtime must come first. Python
  # keeps its objects alive at exit, so leak reports would be the interpreter's.
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE CAMPROJ_LIBASAN OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND CAMPROJ_PYTHON_TEST_ENV LD_PRELOAD=${CAMPROJ_LIBASAN}
       ASAN_OPTIONS=detect_leaks=0:verify_asan_link_order=0
       # camproj.dask's suite adds no C path of its own (its workers call what
       # test_color_views calls), only processes: it runs in the release build.
       CAMPROJ_TEST_SANITIZED=1)
endif()
add_test(NAME python
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/run_pytest.py
                 ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python PROPERTIES
  ENVIRONMENT "${CAMPROJ_PYTHON_TEST_ENV}"
  SKIP_RETURN_CODE 77 LABELS python TIMEOUT 900 COST 30)

# pip install from the source tree into a virtual environment: the whole library is built
# again by setup.py, so this runs in the release stage only (label install).
add_test(NAME python_pip_install
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_pip_install.py
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/pip_install)
set_tests_properties(python_pip_install PROPERTIES
  SKIP_RETURN_CODE 77 LABELS install TIMEOUT 900 COST 90)
