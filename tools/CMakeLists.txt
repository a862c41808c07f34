# The camproj command-line tool (tools/camproj) with the benchmarks it runs. OpenCV is
# used here for what the library must not depend on: image files and the competitor timed
# in the same process.
add_executable(camproj_tool
  camproj/main.cpp
  camproj/cli.cpp
  camproj/points_io.cpp
  camproj/cmd_info.cpp
  camproj/cmd_undistort.cpp
  camproj/cmd_project.cpp
  camproj/cmd_colorize.cpp
  camproj/colorize_stream.cpp
  camproj/cmd_cloud.cpp
  camproj/cmd_convert.cpp
  camproj/cmd_inspect.cpp
  camproj/cmd_bench.cpp
  camproj/lens_figures.cpp
  camproj/report_canvas.cpp
  camproj/image_io.cpp
  bench/bench_projection.cpp
  bench/bench_contexts.cpp
  bench/bench_layouts.cpp
  bench/bench_jacobians.cpp
  bench/bench_points.cpp
  bench/bench_depth.cpp
  bench/bench_clouds.cpp
  bench/bench_views.cpp
  bench/bench_undistortion.cpp
  bench/bench_models.cpp)
set_target_properties(camproj_tool PROPERTIES OUTPUT_NAME camproj)
# libjpeg (libjpeg-dev) checks JPEG streams before OpenCV decodes them (image_io.cpp).
find_package(JPEG REQUIRED)
# The projection benchmark's plain-loop baseline is an OpenMP loop.
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(camproj_tool PRIVATE camproj ${OpenCV_LIBS} JPEG::JPEG OpenMP::OpenMP_CXX)
target_include_directories(camproj_tool SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
# The benchmark against Open3D runs tools/scripts/open3d_depth_bench.py from the source tree.
target_compile_definitions(camproj_tool PRIVATE
  CAMPROJ_TOOL_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/tools/scripts")
if(CAMPROJ_VULKAN)
  # The projection benchmark measures the device's copy bandwidth (the memory bound).
  target_sources(camproj_tool PRIVATE bench/vk_bandwidth.cpp)
  target_include_directories(camproj_tool SYSTEM PRIVATE ${VULKAN_HEADERS_DIR})
  target_compile_definitions(camproj_tool PRIVATE CAMPROJ_TOOL_HAVE_VULKAN=1)
endif()
target_compile_features(camproj_tool PRIVATE cxx_std_17)
target_compile_options(camproj_tool PRIVATE -Wall -Wextra -Wno-missing-field-initializers $<$<BOOL:${CAMPROJ_WERROR}>:-Werror>)
install(TARGETS camproj_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
