/* What every fuzz target checks with: a failed check stops at once, as a crash libFuzzer
 * reports with the input that caused it. */
#ifndef CAMPROJ_FUZZ_CHECK_H
#define CAMPROJ_FUZZ_CHECK_H

#define FUZZ_CHECK(cond)                                                                           \
    do {                                                                                           \
        if (!(cond))                                                                               \
            __builtin_trap();                                                                      \
    } while (0)

#endif
