# The GStreamer plugin "camproj" (element camprojundistort): a module linked with the
# static library, written to ${CMAKE_BINARY_DIR}/gst so that GST_PLUGIN_PATH=<build>/gst
# finds it in the build tree, installed into GStreamer's plugin folder.
pkg_check_modules(GST IMPORTED_TARGET gstreamer-1.0>=1.20 gstreamer-base-1.0 gstreamer-video-1.0)
if(NOT GST_FOUND)
  message(STATUS "camproj: GStreamer's headers not found (libgstreamer1.0-dev, "
                 "libgstreamer-plugins-base1.0-dev): no GStreamer plugin")
  return()
endif()
add_library(gstcamproj MODULE plugin.c camproj_undistort.c)
set_target_properties(gstcamproj PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/gst
  C_VISIBILITY_PRESET hidden)
target_compile_definitions(gstcamproj PRIVATE CAMPROJ_GST_VERSION="${PROJECT_VERSION}"
                           PACKAGE="camproj")
target_link_libraries(gstcamproj PRIVATE camproj_static PkgConfig::GST)
# GLib's and GStreamer's headers are not -Wconversion / -Wpedantic clean.
target_compile_options(gstcamproj PRIVATE -Wall -Wextra -Wshadow -Wno-missing-field-initializers
                       -Wno-unused-parameter $<$<BOOL:${CAMPROJ_WERROR}>:-Werror>)
pkg_get_variable(CAMPROJ_GST_PLUGINS_DIR gstreamer-1.0 pluginsdir)
install(TARGETS gstcamproj LIBRARY DESTINATION ${CAMPROJ_GST_PLUGINS_DIR})

if(CAMPROJ_BUILD_TESTS)
  add_subdirectory(tests)
endif()
