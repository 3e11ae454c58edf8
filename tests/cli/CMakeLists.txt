# Tests of the `mdle` command as a user meets it: errors (errors.tsv, the
# source of docs/ERRORS.md), resource limits, determinism, help texts.
mdle_test(mdle_cli_tests
  SOURCES errors_test.cc limits_test.cc determinism_test.cc help_test.cc run_certify_test.cc tutorial_test.cc
  DEPS nlohmann_json::nlohmann_json)
if(TARGET mdle_cli_tests)
  add_dependencies(mdle_cli_tests mdle_cli)
  target_include_directories(mdle_cli_tests PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(mdle_cli_tests PRIVATE MDLE_EXPECTED_VERSION="${PROJECT_VERSION}")
endif()
