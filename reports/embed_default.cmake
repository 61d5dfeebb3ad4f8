# The default sweep (reports/sweeps/default.json) as a C string: what a
# sweep file without an "ssao" block takes its grid from, so that the
# grid has one spelling. cmake -DIN=default.json -DOUT=x.h -P embed_default.cmake
file(READ ${IN} body)
string(REPLACE "\\" "\\\\" body "${body}")
string(REPLACE "\"" "\\\"" body "${body}")
string(REPLACE "\n" "\\n\"\n\"" body "${body}")
file(WRITE ${OUT} "/* Generated from reports/sweeps/default.json by embed_default.cmake. */\nstatic const char SWEEP_DEFAULT_JSON[] =\n\"${body}\";\n")
