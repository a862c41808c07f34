# smoke.c: the vectorised CPU paths against the generic loops, with the library alone.
add_executable(camproj_smoke smoke.c)
target_link_libraries(camproj_smoke PRIVATE camproj m)
target_compile_options(camproj_smoke PRIVATE ${CAMPROJ_WARNINGS})
add_test(NAME cpu_smoke COMMAND camproj_smoke)
set_tests_properties(cpu_smoke PROPERTIES LABELS cpu TIMEOUT 600)
