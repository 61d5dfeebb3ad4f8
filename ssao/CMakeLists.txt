# ssao: the renderer under test. The only folder that includes GL.
set(SSAO_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/default.pipe)
file(GLOB SHADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/shaders/*)
list(APPEND SSAO_SOURCES ${SHADERS})
# '|' separates the files: a ';' list would be split into arguments.
string(REPLACE ";" "|" SSAO_FILE_LIST "${SSAO_SOURCES}")
set(EMBEDDED ${CMAKE_BINARY_DIR}/generated/ssao_embedded.h)
add_custom_command(OUTPUT ${EMBEDDED}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBEDDED} "-DFILES=${SSAO_FILE_LIST}" -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${SSAO_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake VERBATIM)
# The settings alone (ssao_desc): no GL, for reports/.
add_library(ssaoval_ssao_desc STATIC ssao_desc.c ssao_method.c ssao_pipe.c)
target_include_directories(ssaoval_ssao_desc PUBLIC .)
target_link_libraries(ssaoval_ssao_desc PUBLIC ssaoval_core)
add_library(ssaoval_ssao STATIC ssao.c ssao_gl.c ssao_kernel.c ${EMBEDDED})
target_include_directories(ssaoval_ssao PUBLIC . PRIVATE ${CMAKE_BINARY_DIR}/generated)
# libEGL is opened at run time (ssao_gl.c): only its headers are needed here.
target_link_libraries(ssaoval_ssao PUBLIC ssaoval_scenes ssaoval_ssao_desc PRIVATE PkgConfig::OSMESA ${CMAKE_DL_LIBS})
