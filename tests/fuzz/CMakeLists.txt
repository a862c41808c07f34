# Fuzz targets, one per file reader (calibration formats, COLMAP's images.txt, and the
# tool's point files). Every build compiles them with a replay driver that
# CTest runs over the regression corpus (corpus/<target>/); -DCAMPROJ_FUZZ=ON with clang
# also builds them as libFuzzer programs (see the README, "Fuzzing").
set(CAMPROJ_FUZZ_TARGETS calibration_opencv calibration_ros calibration_colmap calibration_auto
  rig_kalibr rig_basalt posed_images)
foreach(target ${CAMPROJ_FUZZ_TARGETS})
  set(source ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.c)
  if(CAMPROJ_FUZZ)
    add_executable(fuzz_${target} ${source})
    target_link_libraries(fuzz_${target} PRIVATE camproj_static m)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(fuzz_replay_${target} ${source} replay_main.c)
    target_link_libraries(fuzz_replay_${target} PRIVATE camproj m)
    target_compile_options(fuzz_replay_${target} PRIVATE ${CAMPROJ_TEST_WARNINGS})
    add_test(NAME fuzz_corpus_${target}
             COMMAND fuzz_replay_${target} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${target})
    set_tests_properties(fuzz_corpus_${target} PROPERTIES TIMEOUT 300 LABELS fuzz)
  endif()
endforeach()

# The point-file reader of the camproj tool (C++, no OpenCV).
set(points_sources ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_points.cpp
                   ${PROJECT_SOURCE_DIR}/tools/camproj/points_io.cpp)
if(CAMPROJ_FUZZ)
  add_executable(fuzz_points ${points_sources})
  target_link_libraries(fuzz_points PRIVATE camproj_static)
  target_link_options(fuzz_points PRIVATE -fsanitize=fuzzer)
  target_include_directories(fuzz_points PRIVATE ${PROJECT_SOURCE_DIR}/tools/camproj)
else()
  add_executable(fuzz_replay_points ${points_sources} replay_main.c)
  target_link_libraries(fuzz_replay_points PRIVATE camproj)
  target_include_directories(fuzz_replay_points PRIVATE ${PROJECT_SOURCE_DIR}/tools/camproj)
  add_test(NAME fuzz_corpus_points COMMAND fuzz_replay_points ${CMAKE_CURRENT_SOURCE_DIR}/corpus/points)
  set_tests_properties(fuzz_corpus_points PROPERTIES TIMEOUT 300 LABELS fuzz)
endif()
