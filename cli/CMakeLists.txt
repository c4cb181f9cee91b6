add_executable(shadecheck
  main.cpp
  usage_hints.cpp
  render_command.cpp
  validate_command.cpp
  export_command.cpp
  reference_command.cpp
  compare_command.cpp
  compare_fidelity.cpp
  merge_command.cpp
  version.cpp
)
# The commit, for --version: generated at every build (cmake/commit.cmake),
# rewritten only when it changes.
set(SHADECHECK_COMMIT_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/shadecheck_commit.h)
add_custom_target(shadecheck_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${SHADECHECK_COMMIT_HEADER}
          -P ${PROJECT_SOURCE_DIR}/cmake/commit.cmake
  BYPRODUCTS ${SHADECHECK_COMMIT_HEADER}
  COMMENT "shadecheck: the commit for --version")
add_dependencies(shadecheck shadecheck_commit)
target_include_directories(shadecheck PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(shadecheck PRIVATE shadecheck::validate shadecheck::reference shadecheck::exporters
  shadecheck::renderer shadecheck::scene shadecheck::compare CLI11::CLI11
  fmt::fmt nlohmann_json::nlohmann_json shadecheck::warnings
  shadecheck::sanitizers shadecheck::allocator)
# The built-in suite is found from the running executable, never from a path
# compiled in (cli/validate_command.cpp): installed, BINDIR/../DATADIR/
# shadecheck/scenes (this relative path); in the build tree, share/shadecheck/
# scenes beside build/shadecheck (the top CMakeLists.txt copies scenes/ there).
file(RELATIVE_PATH SHADECHECK_SCENES_FROM_BINDIR "/prefix/${CMAKE_INSTALL_BINDIR}"
  "/prefix/${CMAKE_INSTALL_DATADIR}/shadecheck/scenes")
target_compile_definitions(shadecheck PRIVATE
  SHADECHECK_VERSION="${PROJECT_VERSION}"
  SHADECHECK_SCENES_FROM_BINDIR="${SHADECHECK_SCENES_FROM_BINDIR}")
add_dependencies(shadecheck shadecheck_scenes)
# The front door builds build/shadecheck.
set_target_properties(shadecheck PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
# cmake --install: the command in bin/ (exported as shadecheck::shadecheck for
# find_package(shadecheck), cmake/shadecheckConfig.cmake.in), the OpenImageIO
# plugin in lib/shadecheck/ (util/CMakeLists.txt) and the GL worker in bin/
# (reference/CMakeLists.txt), where the command looks for them.
install(TARGETS shadecheck EXPORT shadecheckTargets RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
