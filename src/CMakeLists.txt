# The library: one object library compiled once (position independent), packaged as a
# shared and a static library.
set(CAMPROJ_SOURCES
  core/error.c
  core/status.c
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
  api/views.c
  api/context.c
  api/points.c
  api/weak_perspective.c
  cpu/cpu_backend.c
  cpu/cpu_points.c
  vk/vk_stub.c
)

add_library(camproj_objects OBJECT ${CAMPROJ_SOURCES})
set_target_properties(camproj_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  C_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(camproj_objects
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/shaders)
target_compile_options(camproj_objects PRIVATE ${CAMPROJ_WARNINGS})
target_link_libraries(camproj_objects PUBLIC OpenMP::OpenMP_C)

add_library(camproj SHARED $<TARGET_OBJECTS:camproj_objects>)
add_library(camproj_static STATIC $<TARGET_OBJECTS:camproj_objects>)
foreach(lib camproj camproj_static)
  target_include_directories(${lib} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${lib} PRIVATE OpenMP::OpenMP_C m)
endforeach()
# A static archive's users must link its dependencies themselves.
target_link_libraries(camproj_static INTERFACE OpenMP::OpenMP_C m)
set_target_properties(camproj PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
set_target_properties(camproj_static PROPERTIES OUTPUT_NAME camproj)
add_library(camproj::camproj ALIAS camproj)
add_library(camproj::camproj_static ALIAS camproj_static)
