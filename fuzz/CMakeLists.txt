# Fuzz targets for the readers of outside input: glTF, .pipe, sweep, gate
# and results files, and camera paths. With SSAOVAL_FUZZ=ON (clang; scripts/fuzz.sh) they are libFuzzer
# binaries fuzz_NAME; otherwise replay binaries fuzz_NAME_replay that the
# test suite runs over tests/fuzz/NAME/ (the seeds and every crash found).
set(FUZZ_LIBS_gltf ssaoval_scenes)
set(FUZZ_LIBS_pipe ssaoval_ssao)
set(FUZZ_LIBS_sweep ssaoval_reports)
set(FUZZ_LIBS_gate ssaoval_reports)
set(FUZZ_LIBS_results ssaoval_reports)
set(FUZZ_LIBS_escape ssaoval_core)
set(FUZZ_LIBS_path ssaoval_scenes)
foreach(t gltf pipe sweep gate results escape path)
  if(SSAOVAL_FUZZ)
    set(exe fuzz_${t})
    add_executable(${exe} fuzz_${t}.c fuzz_util.c)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_${t}_replay)
    add_executable(${exe} fuzz_${t}.c fuzz_util.c fuzz_main.c)
    if(BUILD_TESTING)
      add_test(NAME fuzz_replay_${t} COMMAND ${exe} ${CMAKE_SOURCE_DIR}/tests/fuzz/${t})
      set_tests_properties(fuzz_replay_${t} PROPERTIES ENVIRONMENT
        "LSAN_OPTIONS=suppressions=${CMAKE_SOURCE_DIR}/tests/lsan.supp;SSAOVAL_PROGRESS=0")
    endif()
  endif()
  target_include_directories(${exe} PRIVATE .)
  target_link_libraries(${exe} PRIVATE ${FUZZ_LIBS_${t}})
  target_compile_definitions(${exe} PRIVATE SSAOVAL_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes/bundled")
endforeach()
