/* libFuzzer / AFL++ target: camproj_rig_read_memory() as CAMPROJ_RIG_KALIBR. */
#define FUZZ_FORMAT CAMPROJ_RIG_KALIBR
#include "fuzz_rig.h"
