# Writes OUT, a C++ file defining `const char* const NAME` in chassis::bridge
# with the text of IN (the status page, the Foxglove layout): the bridge
# serves them without reading files at run time.
#   cmake -DIN=file -DOUT=file.cpp -DNAME=kSymbol -P embed.cmake
file(READ "${IN}" content)
string(FIND "${content}" ")embedded\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter )embedded\"")
endif()
file(WRITE "${OUT}" "// Generated from ${IN} by embed.cmake; do not edit.\nnamespace chassis::bridge {\nextern const char* const ${NAME};\nconst char* const ${NAME} = R\"embedded(${content})embedded\";\n}  // namespace chassis::bridge\n")
