# Writes OUT: a C++ file holding driver.py (IN) as a raw string, so the
# binary carries the fixed driver (no dependence on the source tree at run time).
file(READ "${IN}" DRIVER)
string(FIND "${DRIVER}" ")SCDRIVER\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${IN} contains the raw-string delimiter )SCDRIVER\"")
endif()
file(WRITE "${OUT}.tmp"
  "// Generated from exporters/blender/driver.py by embed_driver.cmake; do not edit.\n"
  "#include \"exporters/blender/exporter.h\"\n\n"
  "namespace shadecheck::exporters::blender {\n\n"
  "const std::string& driver_source() {\n"
  "    static const std::string text = R\"SCDRIVER(${DRIVER})SCDRIVER\";\n"
  "    return text;\n}\n\n}  // namespace shadecheck::exporters::blender\n")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
