/* libFuzzer / AFL++ target: camproj_calibration_read_memory() as CAMPROJ_CALIBRATION_OPENCV_YAML.
 */
#define FUZZ_FORMAT CAMPROJ_CALIBRATION_OPENCV_YAML
#include "fuzz_calibration.h"
