/**
 * @file camproj/version.h
 * @brief Version macros, the export macro and the runtime version query.
 *
 * Thread-safety: every function here is safe to call from any thread.
 */
#ifndef CAMPROJ_VERSION_H
#define CAMPROJ_VERSION_H

#define CAMPROJ_VERSION_MAJOR 0
#define CAMPROJ_VERSION_MINOR 1
#define CAMPROJ_VERSION_PATCH 0

/** Version as one number: MAJOR * 10000 + MINOR * 100 + PATCH (zstd's scheme). */
#define CAMPROJ_VERSION_NUMBER                                                                     \
    (CAMPROJ_VERSION_MAJOR * 10000 + CAMPROJ_VERSION_MINOR * 100 + CAMPROJ_VERSION_PATCH)

/* CAMPROJ_API marks every exported function. A build that needs another spelling defines
 * it before including any camproj header. Otherwise: on Windows the library's own build
 * exports (CAMPROJ_BUILDING_SHARED, which the build defines) and users of the DLL import
 * (CAMPROJ_SHARED, which the CMake target camproj::camproj defines for them);
 * elsewhere the library is built with hidden visibility and this gives its API the
 * default visibility. */
#ifndef CAMPROJ_API
#if defined(_WIN32) || defined(__CYGWIN__)
#if defined(CAMPROJ_BUILDING_SHARED)
#define CAMPROJ_API __declspec(dllexport)
#elif defined(CAMPROJ_SHARED)
#define CAMPROJ_API __declspec(dllimport)
#else
#define CAMPROJ_API
#endif
#elif defined(__GNUC__) || defined(__clang__)
#define CAMPROJ_API __attribute__((visibility("default")))
#else
#define CAMPROJ_API
#endif
#endif

#ifdef __cplusplus
extern "C" {
#endif

/** The version of the library actually linked, as CAMPROJ_VERSION_NUMBER encodes it. */
CAMPROJ_API unsigned camproj_version(void);

/** The linked library's version as "MAJOR.MINOR.PATCH". Never NULL; static storage. */
CAMPROJ_API const char *camproj_version_string(void);

#ifdef __cplusplus
}
#endif

#endif
