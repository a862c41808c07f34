# The library: one object library compiled once (position independent), packaged as a
# shared and a static library.
set(CAMPROJ_SOURCES
  core/error.c
  core/large_alloc.c
  core/memory.c
  core/status.c
  core/settings.c
  core/names.c
  core/version.c
  core/linalg.c
  core/homogeneous.c
  core/transform.c
  core/rotation.c
  core/pose.c
  core/distortion.c
  core/lens_domain.c
  core/camera.c
  core/prepare.c
  core/project_point.c
  core/project_jacobian.c
  core/ray_lens_jacobian.c
  core/view.c
  core/stereo.c
  core/new_camera.c
  api/views.c
  api/context.c
  api/points.c
  api/weak_perspective.c
  cpu/cpu_backend.c
  cpu/cpu_points.c
  cpu/cpu_project_simd.c
  cpu/cpu_solve_simd.c
  api/resident.c
  api/maps.c
  cpu/cpu_maps.c
  cpu/cpu_map_rows.c
  api/images.c
  api/remap.c
  api/undistorter.c
  api/colors.c
  api/color_accumulator.c
  api/depth.c
  api/depth_cloud.c
  api/jacobians.c
  api/visibility.c
  host/simd.c
  host/team.c
  host/pixel_chunks.c
  host/zbuffer_bins.c
  host/zbuffer_render.c
  host/visibility.c
  host/color_maps.c
  host/view_cone.c
  host/compact_map.c
  host/cloud_rows.c
  host/cloud_rays.c
  host/jacobian_rows.c
  cpu/cpu_remap.c
  cpu/cpu_remap_rows.c
  cpu/cpu_remap_avx2.c
  io/doc.c
  io/text.c
  io/formats.c
  io/calibration.c
  io/calib_opencv.c
  io/calib_ros.c
  io/calib_colmap.c
  io/columns.c
  io/file.c
  io/rig.c
  io/rig_kalibr.c
  io/rig_basalt.c
  io/posed_images.c
)

# ---- the Vulkan backend: kernels compiled to SPIR-V at build time and embedded ----
if(CAMPROJ_VULKAN)
  find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
  find_program(SPIRV_VAL spirv-val REQUIRED)
  # The kernels come from their one list, src/vk/vk_kernels.h: one CP_VK_KERNEL(ID, file,
  # ...) line each.
  set(kernel_list ${CMAKE_CURRENT_SOURCE_DIR}/vk/vk_kernels.h)
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${kernel_list})
  # Only the "CP_VK_KERNEL(ID, file," start of each line is matched: the lines end in
  # backslashes, which would escape CMake's list separators.
  file(READ ${kernel_list} kernel_text)
  string(REGEX MATCHALL "\n +CP_VK_KERNEL\\([A-Z_0-9]+, [a-z_0-9]+," kernel_lines "${kernel_text}")
  set(CAMPROJ_SHADERS "")
  set(CAMPROJ_SHADER_IDS "")
  foreach(line ${kernel_lines})
    string(REGEX MATCH "CP_VK_KERNEL\\(([A-Z_0-9]+), ([a-z_0-9]+)," _ "${line}")
    list(APPEND CAMPROJ_SHADER_IDS ${CMAKE_MATCH_1})
    list(APPEND CAMPROJ_SHADERS ${CMAKE_MATCH_2})
  endforeach()
  if(NOT CAMPROJ_SHADERS)
    message(FATAL_ERROR "no CP_VK_KERNEL lines in ${kernel_list}")
  endif()
  set(shader_dir ${PROJECT_SOURCE_DIR}/shaders)
  set(spirv_files "")
  foreach(shader ${CAMPROJ_SHADERS})
    set(spv ${CMAKE_CURRENT_BINARY_DIR}/shaders/${shader}.spv)
    add_custom_command(OUTPUT ${spv}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/shaders
      COMMAND ${GLSLANG_VALIDATOR} --quiet --target-env vulkan1.1 -V -I${shader_dir}
              --depfile ${spv}.d -o ${spv} ${shader_dir}/${shader}.comp
      COMMAND ${SPIRV_VAL} --target-env vulkan1.1 ${spv}
      DEPENDS ${shader_dir}/${shader}.comp
      DEPFILE ${spv}.d
      COMMENT "SPIR-V: ${shader}.comp (glslangValidator, spirv-val)"
      VERBATIM)
    list(APPEND spirv_files ${spv})
  endforeach()
  set(embedded ${CMAKE_CURRENT_BINARY_DIR}/vk_shaders.c)
  add_custom_command(OUTPUT ${embedded}
    COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded} "-DNAMES=${CAMPROJ_SHADERS}"
            "-DIDS=${CAMPROJ_SHADER_IDS}" "-DFILES=${spirv_files}"
            -P ${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake
    DEPENDS ${spirv_files} ${PROJECT_SOURCE_DIR}/cmake/embed_spirv.cmake
    COMMENT "Embedding SPIR-V kernels"
    VERBATIM)
  list(APPEND CAMPROJ_SOURCES
    vk/vk_loader.c
    vk/vk_device.c
    vk/vk_memory.c
    vk/vk_pipelines.c
    vk/vk_pipeline_cache.c
    vk/vk_stream.c
    vk/vk_dispatch.c
    vk/vk_points.c
    vk/vk_depth.c
    vk/vk_maps.c
    vk/vk_remap.c
    vk/vk_resident.c
    vk/vk_backend.c
    ${embedded})
else()
  list(APPEND CAMPROJ_SOURCES vk/vk_stub.c)
endif()

add_library(camproj_objects OBJECT ${CAMPROJ_SOURCES})
set_target_properties(camproj_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  C_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(camproj_objects
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/shaders)
# No contraction into fused multiply-adds anywhere (GCC's default in ISO C, not Clang's, and
# on aarch64 FMA is baseline): every code path and compiler rounds the same operations.
target_compile_options(camproj_objects PRIVATE ${CAMPROJ_WARNINGS} -ffp-contract=off)
# The export side of CAMPROJ_API (camproj/version.h); users of the shared library get the
# import side through the target's interface.
target_compile_definitions(camproj_objects PRIVATE CAMPROJ_BUILDING_SHARED=1)
# The test hooks (core/settings.h): only in a build made for the test suites.
if(CAMPROJ_TEST_HOOKS)
  target_compile_definitions(camproj_objects PRIVATE CAMPROJ_TEST_HOOKS=1)
endif()
target_link_libraries(camproj_objects PUBLIC OpenMP::OpenMP_C)
# Calibration files (src/io) parse YAML and JSON with Debian's libyaml.
target_include_directories(camproj_objects SYSTEM PRIVATE ${YAML_INCLUDE_DIRS})
if(CAMPROJ_VULKAN)
  # Headers only: the loader is opened at run time (src/vk/vk_loader.h).
  target_include_directories(camproj_objects SYSTEM PRIVATE ${VULKAN_HEADERS_DIR})
  set(CAMPROJ_SYSTEM_LIBS ${YAML_LINK_LIBRARIES} m Threads::Threads ${CMAKE_DL_LIBS})
else()
  set(CAMPROJ_SYSTEM_LIBS ${YAML_LINK_LIBRARIES} m Threads::Threads)
endif()

add_library(camproj SHARED $<TARGET_OBJECTS:camproj_objects>)
add_library(camproj_static STATIC $<TARGET_OBJECTS:camproj_objects>)
foreach(lib camproj camproj_static)
  target_include_directories(${lib} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${lib} PRIVATE OpenMP::OpenMP_C ${CAMPROJ_SYSTEM_LIBS})
endforeach()
if(WIN32)
  target_compile_definitions(camproj INTERFACE CAMPROJ_SHARED=1)
endif()
# A static archive's users must link its dependencies themselves.
target_link_libraries(camproj_static INTERFACE OpenMP::OpenMP_C ${CAMPROJ_SYSTEM_LIBS})
set_target_properties(camproj PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
set_target_properties(camproj_static PROPERTIES OUTPUT_NAME camproj)
add_library(camproj::camproj ALIAS camproj)
add_library(camproj::camproj_static ALIAS camproj_static)

# The row kernels of maps and remap are written as selects for the vectoriser; without
# trapping math it may evaluate both sides of a select (IEEE results are unchanged).
# No contraction into fused multiply-adds in the AVX2 and AVX-512 variants (GCC's default in
# ISO C, not Clang's): the vectorised projection must give the generic path's bits. (Clang
# reports a loop its sanitizer instrumentation keeps scalar as an error under -Werror; the
# pragma is a request, and such a build is correct, only slower.)
set_source_files_properties(cpu/cpu_map_rows.c cpu/cpu_remap.c cpu/cpu_remap_rows.c
                            cpu/cpu_remap_avx2.c cpu/cpu_project_simd.c
                            cpu/cpu_solve_simd.c host/cloud_rows.c host/compact_map.c
                            PROPERTIES COMPILE_OPTIONS
                            "-fno-trapping-math;-fno-math-errno;-ffp-contract=off;$<$<C_COMPILER_ID:Clang>:-Wno-pass-failed>")
# The fuzz targets read files: no path of theirs reaches the SIMD loops of projection, maps
# and remap, whose many unrolled variants take clang minutes under AddressSanitizer (the
# remap rows alone 170 s, 24 s without). They are built uninstrumented there, so the fuzz
# build is not CI's longest stage; every other build instruments them.
if(CAMPROJ_FUZZ)
  set_property(SOURCE cpu/cpu_map_rows.c cpu/cpu_remap_rows.c cpu/cpu_remap_avx2.c
               cpu/cpu_project_simd.c cpu/cpu_solve_simd.c APPEND PROPERTY COMPILE_OPTIONS
               -fno-sanitize=address,undefined,fuzzer-no-link)
endif()
