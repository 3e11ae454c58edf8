file(GLOB MDLE_VERIFY_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
# reference_sim.cc: the soundness tests' independent simulator (test-only).
mdle_test(mdle_verify_tests SOURCES ${MDLE_VERIFY_TEST_SOURCES} ${CMAKE_CURRENT_SOURCE_DIR}/reference_sim.cc
  DEPS mdle::verify mpfr gmp)
