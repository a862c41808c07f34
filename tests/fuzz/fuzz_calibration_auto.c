/* libFuzzer / AFL++ target: camproj_calibration_read_memory() as CAMPROJ_CALIBRATION_AUTO. */
#define FUZZ_FORMAT CAMPROJ_CALIBRATION_AUTO
#include "fuzz_calibration.h"
