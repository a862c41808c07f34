# End-to-end tests of the camproj tool (tools/camproj): every subcommand on opencv-doc's
# photographs and calibration and on data the tests generate, checked by cli_check
# against OpenCV and exact references. One CTest test per case of test_cli.sh.
add_executable(cli_check cli_check.cpp)
target_link_libraries(cli_check PRIVATE camproj ${OpenCV_LIBS})
target_include_directories(cli_check SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_features(cli_check PRIVATE cxx_std_17)

# inspect_check: camproj inspect's figures against OpenCV (cv::omnidir from ccalib) and the
# lens models' closed forms.
add_executable(inspect_check inspect_check.cpp)
target_link_libraries(inspect_check PRIVATE camproj ${OpenCV_LIBS})
target_include_directories(inspect_check SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_features(inspect_check PRIVATE cxx_std_17)

foreach(case usage info convert project undistort inspect bench)
  add_test(NAME cli_${case} COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.sh ${case})
  set_tests_properties(cli_${case} PROPERTIES
    ENVIRONMENT "CAMPROJ=$<TARGET_FILE:camproj_tool>;CLI_CHECK=$<TARGET_FILE:cli_check>;INSPECT_CHECK=$<TARGET_FILE:inspect_check>;DATA=${CAMPROJ_SAMPLE_DATA};VERSION=${PROJECT_VERSION};WORK=${CMAKE_CURRENT_BINARY_DIR}/work;CLI_SANITIZED=$<BOOL:${CAMPROJ_SANITIZE}>"
    SKIP_RETURN_CODE 77
    LABELS cli
    TIMEOUT 600)
endforeach()
# The longest start first (seconds under the sanitizers, measured): see tests/CMakeLists.txt.
set_tests_properties(cli_project PROPERTIES COST 60)
set_tests_properties(cli_usage cli_inspect PROPERTIES COST 45)
# cli_bench (not run under the sanitizers) takes 26 s in the release run: not last either.
set_tests_properties(cli_bench PROPERTIES COST 30)

# Depth images and clouds against Open3D (python3-open3d, for Debian's /usr/bin/python3),
# through the tool; skipped (77) where Open3D is not installed.
find_program(CAMPROJ_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(CAMPROJ_SYSTEM_PYTHON3)
  add_test(NAME open3d
           COMMAND ${CAMPROJ_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/../open3d/test_open3d.py
                   $<TARGET_FILE:camproj_tool> $<TARGET_FILE:cli_check>
                   ${CMAKE_CURRENT_BINARY_DIR}/work/open3d)
  set_tests_properties(open3d PROPERTIES SKIP_RETURN_CODE 77 LABELS cli TIMEOUT 600)
endif()
