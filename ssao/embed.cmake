# Embeds text files as C string constants: cmake -DOUT=x.h -DFILES="a|b" -P embed.cmake
set(text "/* Generated from ssao/shaders and ssao/default.pipe by embed.cmake. */\n")
string(REPLACE "|" ";" FILES "${FILES}")
set(table "")
foreach(f ${FILES})
  get_filename_component(name ${f} NAME)
  string(MAKE_C_IDENTIFIER ${name} id)
  file(READ ${f} body)
  string(REPLACE "\\" "\\\\" body "${body}")
  string(REPLACE "\"" "\\\"" body "${body}")
  string(REPLACE "\n" "\\n\"\n\"" body "${body}")
  string(APPEND text "static const char ssao_src_${id}[] =\n\"${body}\";\n")
  string(APPEND table "    {\"${name}\", ssao_src_${id}},\n")
endforeach()
# Every embedded file by its name: what the method table names, and what
# ssao_source_hash hashes (all of them: none can be left out of the hash).
string(APPEND text "static const struct { const char *name, *text; } ssao_embedded[] = {\n${table}};\n")
file(WRITE ${OUT} "${text}")
