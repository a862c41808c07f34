/* libFuzzer / AFL++ target: camproj_calibration_read_memory() as CAMPROJ_CALIBRATION_COLMAP_TEXT.
 */
#define FUZZ_FORMAT CAMPROJ_CALIBRATION_COLMAP_TEXT
#include "fuzz_calibration.h"
