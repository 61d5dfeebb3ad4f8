# Writes OUT (a C file defining ssaoval_build_id): a hash of every source
# file compiled into ssaoval (C, C++, GLSL, the built-in .pipe), named by
# their paths relative to ROOT, so that the same sources give the same id in
# any checkout. Run at build time by CMakeLists.txt whenever a source
# changes; OUT is rewritten only when the id changes.
file(GLOB_RECURSE files RELATIVE "${ROOT}"
  "${ROOT}/core/*.c" "${ROOT}/core/*.h" "${ROOT}/core/*.cpp" "${ROOT}/core/*.in"
  "${ROOT}/scenes/*.c" "${ROOT}/scenes/*.h" "${ROOT}/scenes/*.cpp"
  "${ROOT}/ssao/*.c" "${ROOT}/ssao/*.h" "${ROOT}/ssao/*.frag" "${ROOT}/ssao/*.vert"
  "${ROOT}/ssao/*.glsl" "${ROOT}/ssao/*.pipe"
  "${ROOT}/reference/*.c" "${ROOT}/reference/*.h" "${ROOT}/metrics/*.c" "${ROOT}/metrics/*.h"
  "${ROOT}/reports/*.c" "${ROOT}/reports/*.h" "${ROOT}/runner/*.c" "${ROOT}/runner/*.h"
  "${ROOT}/cli/*.c" "${ROOT}/cli/*.h" "${ROOT}/CMakeLists.txt")
list(FILTER files EXCLUDE REGEX "(^|/)(gen|examples)/")
list(SORT files)
set(all "")
foreach(f IN LISTS files)
  file(SHA256 "${ROOT}/${f}" h)
  string(APPEND all "${f} ${h}\n")
endforeach()
string(SHA256 id "${all}")
string(SUBSTRING "${id}" 0 16 id)
set(text "/* Generated at build time by core/build_id.cmake: do not edit. */\nconst char ssaoval_build_id[] = \"${id}\";\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT "${old}" STREQUAL "${text}")
  file(WRITE "${OUT}" "${text}")
endif()
