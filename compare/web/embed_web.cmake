# Writes OUT: a C++ file defining `const char* NAMESPACE::FUNCTION()` that
# returns the text of IN (a page's JavaScript or CSS) as a raw string, so that
# the file is linted as itself (ctest web.lint) and the binary carries it (no
# dependence on the source tree at run time). HEADER declares FUNCTION.
file(READ "${IN}" TEXT)
string(FIND "${TEXT}" ")SCWEB\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter )SCWEB\"")
endif()
file(WRITE "${OUT}.tmp"
  "// Generated from ${NAME} by compare/web/embed_web.cmake; do not edit.\n"
  "#include \"${HEADER}\"\n\n"
  "namespace ${NAMESPACE} {\n\n"
  "const char* ${FUNCTION}() {\n"
  "    return R\"SCWEB(${TEXT})SCWEB\";\n}\n\n}  // namespace ${NAMESPACE}\n")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
