file(GLOB MDLE_AUTOMATA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
mdle_test(mdle_automata_tests SOURCES ${MDLE_AUTOMATA_TEST_SOURCES} DEPS mdle::automata)
# cli_exec_test.cc runs the built `mdle` binary (MDLE_CLI_PATH).
if(TARGET mdle_automata_tests AND TARGET mdle_cli)
  add_dependencies(mdle_automata_tests mdle_cli)
endif()
