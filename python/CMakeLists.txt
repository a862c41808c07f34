# The Python module camproj: the C extension camproj._camproj (python/src, linked with the
# static library so that it is one self-contained file) and the package's Python files,
# laid out in ${CMAKE_BINARY_DIR}/python so that PYTHONPATH=<build>/python imports it from
# the build tree. setup.py builds the same target for pip.
#
# Debian's python3 (/usr/bin/python3) is the default interpreter: python3-numpy,
# python3-opencv and python3-pytest are installed for it, not for another python3 that may
# come first on PATH. -DPython3_EXECUTABLE=... picks another.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
if(NOT Python3_Development.Module_FOUND)
  message(STATUS "camproj: Python's headers not found (python3-dev): no Python module")
  return()
endif()

set(CAMPROJ_PYTHON_SOURCES
  src/arguments.c src/arrays.c src/calibration.c src/camera.c src/colors.c src/context.c src/depth.c src/errors.c
  src/images.c src/module.c src/names.c src/points.c src/resident.c src/results.c src/transforms.c
  src/depth_rays.c src/lens.c src/rig.c src/stereo.c src/posed_images.c
  src/color_accumulator.c)
Python3_add_library(camproj_python MODULE WITH_SOABI ${CAMPROJ_PYTHON_SOURCES})
set_target_properties(camproj_python PROPERTIES
  OUTPUT_NAME _camproj
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/camproj
  C_VISIBILITY_PRESET hidden)
target_link_libraries(camproj_python PRIVATE camproj_static)
if(CAMPROJ_VULKAN)
  # Context(vulkan_import=) and Context.vulkan_handles need camproj/vulkan.h's types.
  target_compile_definitions(camproj_python PRIVATE CPY_VULKAN=1)
  target_include_directories(camproj_python SYSTEM PRIVATE ${VULKAN_HEADERS_DIR})
endif()
# libyaml linked in too (Debian's libyaml.a is position-independent), so that the module
# (and the wheel) needs no libyaml on the machine it is installed on: only libc, libm and
# libgomp (gcc's OpenMP runtime), which every Debian system has. --as-needed drops the
# shared libyaml the static library's interface also names.
find_library(CAMPROJ_YAML_STATIC NAMES libyaml.a)
if(CAMPROJ_YAML_STATIC AND NOT CAMPROJ_SANITIZE)
  target_link_libraries(camproj_python PRIVATE ${CAMPROJ_YAML_STATIC})
  target_link_options(camproj_python PRIVATE -Wl,--as-needed -Wl,--exclude-libs,libyaml.a)
endif()
# Python's headers are not -Wconversion / -Wpedantic clean; the project's other warnings hold.
target_compile_options(camproj_python PRIVATE -Wall -Wextra -Wshadow -Wstrict-prototypes
                       -Wno-missing-field-initializers -Wno-unused-parameter
                       $<$<BOOL:${CAMPROJ_WERROR}>:-Werror>)

# The package's Python files next to the module, copied again whenever one changes.
set(CAMPROJ_PYTHON_FILES __init__.py __main__.py _files.py _info.py _views.py dask.py dask.pyi py.typed bench.py)
set(CAMPROJ_PYTHON_COPIES)
foreach(file ${CAMPROJ_PYTHON_FILES})
  set(copy ${CMAKE_BINARY_DIR}/python/camproj/${file})
  add_custom_command(OUTPUT ${copy}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/camproj/${file} ${copy}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/camproj/${file})
  list(APPEND CAMPROJ_PYTHON_COPIES ${copy})
endforeach()
add_custom_target(camproj_python_files ALL DEPENDS ${CAMPROJ_PYTHON_COPIES})
add_dependencies(camproj_python camproj_python_files)

# The type stubs, generated from the module just linked: their enumerations are the
# module's, which come from the library's lists (python/gen_stubs.py).
# Under AddressSanitizer the module needs ASan's runtime loaded first in the interpreter
# that imports it (as the Python suite runs it), and Python's objects kept at exit are not
# leaks of the module's.
set(CAMPROJ_STUB_ENV "")
if(CAMPROJ_SANITIZE)
  execute_process(COMMAND ${CMAKE_C_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE CAMPROJ_STUB_LIBASAN OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(CAMPROJ_STUB_ENV ${CMAKE_COMMAND} -E env LD_PRELOAD=${CAMPROJ_STUB_LIBASAN}
      ASAN_OPTIONS=detect_leaks=0:verify_asan_link_order=0)
endif()
set(CAMPROJ_STUB ${CMAKE_BINARY_DIR}/python/camproj/__init__.pyi)
add_custom_command(OUTPUT ${CAMPROJ_STUB}
  COMMAND ${CAMPROJ_STUB_ENV} ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/gen_stubs.py
          ${CMAKE_CURRENT_SOURCE_DIR}/camproj/__init__.pyi.in $<TARGET_FILE:camproj_python>
          ${CAMPROJ_STUB}
  DEPENDS camproj_python ${CMAKE_CURRENT_SOURCE_DIR}/gen_stubs.py
          ${CMAKE_CURRENT_SOURCE_DIR}/camproj/__init__.pyi.in
  COMMENT "Python stubs from the module"
  VERBATIM)
add_custom_target(camproj_python_stubs ALL DEPENDS ${CAMPROJ_STUB})

if(CAMPROJ_BUILD_TESTS)
  add_subdirectory(tests)
endif()
