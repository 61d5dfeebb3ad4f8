# Benchmarks: ratios measured side by side in one run, never timed tests.
# `cmake --build build --target bench` runs them; bench/README.md says what
# each one measures and its target.
add_library(ssaoval_bench_util STATIC bench_util.c)
target_include_directories(ssaoval_bench_util PUBLIC .)
target_link_libraries(ssaoval_bench_util PUBLIC ssaoval_core)

add_executable(bench_reference bench_reference.c)
target_link_libraries(bench_reference PRIVATE ssaoval_reference ssaoval_ssao_desc ssaoval_bench_util embree)
target_compile_definitions(bench_reference PRIVATE
  SSAOVAL_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes/bundled")

add_executable(bench_ssao bench_ssao.c)
target_link_libraries(bench_ssao PRIVATE ssaoval_ssao ssaoval_reference ssaoval_bench_util)
# The tests' alpha-mask scene (tests/masked_scene.h).
target_include_directories(bench_ssao PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_compile_definitions(bench_ssao PRIVATE SSAOVAL_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes/bundled")

add_executable(bench_metrics bench_metrics.c)
target_link_libraries(bench_metrics PRIVATE ssaoval_metrics ssaoval_bench_util)

add_custom_target(bench
  COMMAND bench_metrics --json ${CMAKE_BINARY_DIR}/bench_metrics.json
  COMMAND bench_reference --json ${CMAKE_BINARY_DIR}/bench_reference.json
  COMMAND bench_ssao --json ${CMAKE_BINARY_DIR}/bench_ssao.json
  DEPENDS bench_metrics bench_reference bench_ssao
  USES_TERMINAL)

# A smoke run at toy sizes keeps the benchmarks building and running; it
# checks that they finish and write their report, never how fast they were.
if(BUILD_TESTING)
  add_test(NAME bench_smoke COMMAND bash -c
    "$<TARGET_FILE:bench_metrics> --size 64x36 --rounds 1 --json bench_metrics_smoke.json && \
     $<TARGET_FILE:bench_reference> --size 32x18 --spp 32 --rounds 1 --json bench_reference_smoke.json && \
     $<TARGET_FILE:bench_ssao> --size 48x27 --rounds 1 --json bench_ssao_smoke.json && \
     python3 -c 'import json; [json.load(open(f))[\"summary\"] for f in (\"bench_metrics_smoke.json\", \"bench_reference_smoke.json\", \"bench_ssao_smoke.json\")]'")
  # bench_ssao renders with OSMesa: the same suppressions of its own leaks as the tests.
  set_tests_properties(bench_smoke PROPERTIES ENVIRONMENT
    "SSAOVAL_PROGRESS=0;MESA_SHADER_CACHE_DISABLE=true;LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/lsan.supp")
endif()
