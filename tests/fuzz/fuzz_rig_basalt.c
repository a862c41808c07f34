/* libFuzzer / AFL++ target: camproj_rig_read_memory() as CAMPROJ_RIG_BASALT. */
#define FUZZ_FORMAT CAMPROJ_RIG_BASALT
#include "fuzz_rig.h"
