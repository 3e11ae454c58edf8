file(GLOB MDLE_OPTIMISE_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
mdle_test(mdle_optimise_tests SOURCES ${MDLE_OPTIMISE_TEST_SOURCES} DEPS mdle::optimise mdle::automata)
