cmake_minimum_required(VERSION 3.25)
project(ssaoval VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(SSAOVAL_WERROR "Treat warnings as errors" OFF)
option(SSAOVAL_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(SSAOVAL_FUZZ "Build the libFuzzer targets (clang; scripts/fuzz.sh)" OFF)

# Truncation of messages into fixed buffers is intended (snprintf is bounded).
add_compile_options(-Wall -Wextra)
if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
  add_compile_options(-Wno-format-truncation)
endif()
if(SSAOVAL_WERROR)
  add_compile_options(-Werror)
endif()
if(SSAOVAL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SSAOVAL_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SSAOVAL_FUZZ needs clang (CC=clang CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# M_PI and friends under strict C11.
add_compile_definitions(_DEFAULT_SOURCE)

find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(embree 3 REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(draco REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)
find_package(Threads REQUIRED)
pkg_check_modules(CJSON REQUIRED IMPORTED_TARGET libcjson)
find_package(NLopt REQUIRED) # runner/tune.c: target NLopt::nlopt

# Debian's OpenImageIO target names an opencv4 include folder that does not
# exist; CMake refuses to generate until it is filtered out.
foreach(prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(dirs OpenImageIO::OpenImageIO ${prop})
  if(dirs)
    list(FILTER dirs EXCLUDE REGEX "opencv4")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${prop} "${dirs}")
  endif()
endforeach()

configure_file(core/version.h.in ${CMAKE_BINARY_DIR}/generated/version.h @ONLY)
# The build's identity: a hash of the sources compiled in, remade whenever
# one changes (core/build_id.h).
file(GLOB_RECURSE SSAOVAL_ID_SOURCES CONFIGURE_DEPENDS
  core/*.c core/*.h core/*.cpp core/*.in scenes/*.c scenes/*.h scenes/*.cpp
  ssao/*.c ssao/*.h ssao/*.frag ssao/*.vert ssao/*.glsl ssao/*.pipe
  reference/*.c reference/*.h metrics/*.c metrics/*.h reports/*.c reports/*.h
  runner/*.c runner/*.h cli/*.c cli/*.h)
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/generated/build_id.c
  COMMAND ${CMAKE_COMMAND} -DROOT=${CMAKE_SOURCE_DIR}
          -DOUT=${CMAKE_BINARY_DIR}/generated/build_id.c -P ${CMAKE_SOURCE_DIR}/core/build_id.cmake
  DEPENDS ${SSAOVAL_ID_SOURCES} ${CMAKE_SOURCE_DIR}/CMakeLists.txt core/build_id.cmake
  COMMENT "ssaoval build id")

# core: plain C shared by every module (errors, files, images, camera, rng).
add_library(ssaoval_core STATIC
  core/ao_error.c core/fsutil.c core/image.c core/image_exr.c core/image_oiio.cpp
  core/camera.c core/progress.c core/jsonout.c core/strlist.c core/escape.c core/meta_keys.c
  ${CMAKE_BINARY_DIR}/generated/build_id.c)
target_include_directories(ssaoval_core PUBLIC core ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(ssaoval_core PUBLIC OpenEXR::OpenEXRCore OpenImageIO::OpenImageIO
  PkgConfig::CJSON Threads::Threads m)

# scenes: glTF loading (tinygltf; Draco meshes through libdraco) and writing,
# camera selection.
add_library(ssaoval_scenes STATIC scenes/scene.c scenes/scene_gltf.cpp scenes/scene_draco.cpp
  scenes/scene_schema.c scenes/scene_writer.c scenes/camera_path.c)
target_include_directories(ssaoval_scenes PUBLIC scenes)
# Draco links statically, after stb: Debian's libdraco carries its own copy of
# tinygltf (another version, another layout) and of stb. Linked as a shared
# library, its tinygltf can interpose Debian's libtinygltf (whichever loads
# first wins: 'FS callback[s] not set', or worse); as an archive, only the
# decoder's members are pulled, provided libtinygltf's stb symbols are
# already resolved by libstb when the archive is scanned (under --as-needed
# libstb would not count, nothing of ours calling it: hence no-as-needed).
target_link_libraries(ssaoval_scenes PUBLIC ssaoval_core
  PRIVATE TinyGLTF::TinyGLTF "-Wl,--push-state,--no-as-needed" PkgConfig::STB
  "-Wl,--pop-state" draco::draco_static)

# reference: ray-cast AO with Embree; its settings and channel names alone
# (rtao_desc) build without Embree, for reports/.
add_library(ssaoval_rtao_desc STATIC reference/rtao_desc.c)
target_include_directories(ssaoval_rtao_desc PUBLIC reference)
target_link_libraries(ssaoval_rtao_desc PUBLIC ssaoval_core)
add_library(ssaoval_reference STATIC reference/rtao.c reference/rtao_screen.c reference/rtao_sampling.c)
target_include_directories(ssaoval_reference PUBLIC reference)
target_link_libraries(ssaoval_reference PUBLIC ssaoval_scenes ssaoval_rtao_desc PRIVATE embree)
# The sample generator is the reference's hot loop besides Embree; -O3 lets
# GCC vectorise its 16 lanes; no errno branch on sqrtf and no trap semantics
# (neither changes a value) let it if-convert the map
# (bench/bench_reference measures it).
set_source_files_properties(reference/rtao_sampling.c reference/rtao.c PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math")

# ssao: the renderer under test, OpenGL on OSMesa.
add_subdirectory(ssao)

# metrics: error, banding, noise (plain C, no GL, no Embree).
add_library(ssaoval_metrics STATIC metrics/metric.c metrics/metric_banding.c metrics/metric_json.c
  metrics/metric_split.c metrics/metric_motion.c metrics/metric_conventions.c)
target_include_directories(ssaoval_metrics PUBLIC metrics)
# bench/bench_metrics: -O3 vectorises the SSIM and banding loops (values unchanged).
set_source_files_properties(metrics/metric.c metrics/metric_banding.c PROPERTIES COMPILE_OPTIONS "-O3")
target_link_libraries(ssaoval_metrics PUBLIC ssaoval_core)

# reports: plan expansion, collect and merge, the HTML report and CI gates.
# Plain C: no GL, no Embree (only the renderers' settings and names).
# The default sweep's grid, one spelling: reports/sweeps/default.json.
add_custom_command(OUTPUT ${CMAKE_BINARY_DIR}/generated/sweep_default.h
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_SOURCE_DIR}/reports/sweeps/default.json
          -DOUT=${CMAKE_BINARY_DIR}/generated/sweep_default.h -P ${CMAKE_SOURCE_DIR}/reports/embed_default.cmake
  DEPENDS reports/sweeps/default.json reports/embed_default.cmake VERBATIM)
add_library(ssaoval_reports STATIC ${CMAKE_BINARY_DIR}/generated/sweep_default.h reports/sweep_race.c reports/sweep_plan.c reports/sweep_points.c
  reports/sweep_scenes.c reports/sweep_own.c reports/sweep_load.c reports/sweep_collect.c reports/sweep_split.c reports/sweep_seeds.c reports/sweep_record.c reports/result_keys.c
  reports/report_model.c reports/report.c reports/report_images.c reports/report_plots.c reports/report_split.c reports/report_motion.c
  reports/report_svg.c reports/gate.c reports/gate_file.c reports/gate_output.c reports/tune_page.c)
target_include_directories(ssaoval_reports PUBLIC reports)
target_link_libraries(ssaoval_reports PUBLIC ssaoval_scenes ssaoval_metrics ssaoval_ssao_desc
  ssaoval_rtao_desc)

# runner: what drives the renderers: sweep execution (references, points,
# cache, jobs, shards) and the stability cases.
add_library(ssaoval_runner STATIC runner/sweep_run.c runner/sweep_scene.c runner/sweep_point.c
  runner/point_renderer.c
  runner/point_renderer_gl.c runner/point_renderer_command.c runner/stability.c runner/external.c
  runner/external_check.c runner/view_finder.c runner/tune.c runner/tune_eval.c runner/tune_output.c runner/tune_grid.c)
target_compile_definitions(ssaoval_runner PRIVATE SWEEP_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes/bundled")
target_include_directories(ssaoval_runner PUBLIC runner)
target_link_libraries(ssaoval_runner PUBLIC ssaoval_reports ssaoval_reference ssaoval_ssao NLopt::nlopt)

add_executable(ssaoval cli/main.c cli/cli_common.c cli/cmd_scene.c cli/cmd_reference.c
  cli/cmd_render.c cli/cmd_compare.c cli/cmd_sweep.c cli/cmd_report.c cli/cmd_gate.c
  cli/cmd_stability.c cli/cmd_gl_info.c cli/cmd_reproduce.c cli/cli_record.c
  cli/cmd_views.c cli/cmd_motion.c cli/cli_path.c cli/cmd_tune.c)
target_include_directories(ssaoval PRIVATE cli)
# The bundled scenes, where stability finds them by default (--scenes DIR otherwise).
target_compile_definitions(ssaoval PRIVATE SSAOVAL_SCENES_DIR="${CMAKE_SOURCE_DIR}/scenes/bundled")
target_link_libraries(ssaoval PRIVATE ssaoval_runner)

add_executable(ssaoval-gen-scenes scenes/gen/gen_scenes.c)
target_link_libraries(ssaoval-gen-scenes PRIVATE ssaoval_scenes)

include(CTest)
add_subdirectory(bench)
add_subdirectory(fuzz)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
