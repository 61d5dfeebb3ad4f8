# Unit, analytic, metamorphic and end-to-end tests, all under ctest.
set(TEST_ENV "MESA_SHADER_CACHE_DISABLE=true;SSAOVAL_PROGRESS=0;LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/lsan.supp:print_suppressions=0;ASAN_OPTIONS=detect_leaks=1")

function(ssaoval_test name)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE ${ARGN})
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${TEST_ENV}")
endfunction()

ssaoval_test(test_scene ssaoval_scenes)
# The Draco decoder against meshes encoded by libdraco in the test (C++).
# Its encoder comes from ssaoval_scenes' own link of the Draco archive, which
# must stay after libtinygltf and libstb (see the top CMakeLists.txt).
add_executable(test_draco test_draco.cpp)
target_link_libraries(test_draco PRIVATE ssaoval_scenes)
add_test(NAME test_draco COMMAND test_draco)
set_tests_properties(test_draco PROPERTIES ENVIRONMENT "${TEST_ENV}")
ssaoval_test(test_image ssaoval_core)
ssaoval_test(test_metrics ssaoval_metrics)
ssaoval_test(test_reference ssaoval_reference)
ssaoval_test(test_screen_space ssaoval_reference)
ssaoval_test(test_ssao ssaoval_ssao ssaoval_reference)
# reports/ alone, no renderer: it links only if reports/ needs neither GL nor Embree.
ssaoval_test(test_reports ssaoval_reports)
target_compile_definitions(test_reports PRIVATE SSAOVAL_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes/bundled")
ssaoval_test(test_runner ssaoval_runner)
target_compile_definitions(test_runner PRIVATE SSAOVAL_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes/bundled")
target_compile_definitions(test_ssao PRIVATE SSAOVAL_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes/bundled")
target_compile_definitions(test_reference PRIVATE SSAOVAL_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes/bundled")

# End-to-end: the CLI as a user runs it.
add_test(NAME cli_e2e COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_e2e.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME views COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/views.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME corpus COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/corpus.sh $<TARGET_FILE:ssaoval> ${CMAKE_CURRENT_SOURCE_DIR})
add_test(NAME bundled_scenes_regenerate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/regenerate.sh $<TARGET_FILE:ssaoval-gen-scenes> ${CMAKE_SOURCE_DIR}/scenes/bundled)
add_test(NAME sweep COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME report_browser COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_browser.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/report-screenshot.png)
add_test(NAME gate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/gate.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME ci_gate COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ci_gate.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
add_test(NAME distributed COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/distributed.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME provenance COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/provenance.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME validator COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/validator.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME joins COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/joins.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME slurm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME hostile COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME own_ao COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/own_ao.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME engines COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/engines.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME verdicts COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/verdicts.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME split COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/split.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME real_chain COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/real_chain.sh $<TARGET_FILE:ssaoval> ${CMAKE_SOURCE_DIR})
add_test(NAME stability COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/stability.sh $<TARGET_FILE:ssaoval>)
set_tests_properties(cli_e2e corpus views bundled_scenes_regenerate sweep report_browser gate ci_gate stability provenance distributed validator hostile joins slurm verdicts own_ao engines split real_chain
  PROPERTIES ENVIRONMENT "${TEST_ENV}")
