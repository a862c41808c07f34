/**
 * @file camproj/camproj.h
 * @brief Umbrella header: includes every public header of camproj.
 */
#ifndef CAMPROJ_CAMPROJ_H
#define CAMPROJ_CAMPROJ_H

#include "camproj/version.h"
#include "camproj/status.h"
#include "camproj/memory.h"
#include "camproj/types.h"
#include "camproj/homogeneous.h"
#include "camproj/transform.h"
#include "camproj/rotation.h"
#include "camproj/pose.h"
#include "camproj/distortion.h"
#include "camproj/camera.h"
#include "camproj/context.h"
#include "camproj/points.h"
#include "camproj/jacobians.h"
#include "camproj/weak_perspective.h"
#include "camproj/new_camera.h"
#include "camproj/image.h"
#include "camproj/maps.h"
#include "camproj/remap.h"
#include "camproj/undistorter.h"
#include "camproj/colors.h"
#include "camproj/color_accumulator.h"
#include "camproj/depth.h"
#include "camproj/depth_cloud.h"
#include "camproj/visibility.h"
#include "camproj/calibration.h"
#include "camproj/rig.h"
#include "camproj/posed_images.h"
#include "camproj/stereo.h"
/* camproj/vulkan.h is not included: it needs the Vulkan headers. */

#endif
