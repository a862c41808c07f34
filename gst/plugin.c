/* The GStreamer plugin "camproj": its elements. */
#include <gst/gst.h>

#include "camproj_undistort.h"

#ifndef PACKAGE
#define PACKAGE "camproj"
#endif

static gboolean plugin_init(GstPlugin *plugin)
{
    return gst_element_register(plugin, "camprojundistort", GST_RANK_NONE, CAMPROJ_TYPE_UNDISTORT);
}

GST_PLUGIN_DEFINE(GST_VERSION_MAJOR, GST_VERSION_MINOR, camproj,
                  "Camera models and undistortion (camproj: CPU and Vulkan)", plugin_init,
                  CAMPROJ_GST_VERSION, "MIT/X11", "camproj", "camproj")
