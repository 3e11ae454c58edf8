file(GLOB MDLE_GEOMETRY_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
mdle_test(mdle_geometry_tests
  SOURCES ${MDLE_GEOMETRY_TEST_SOURCES}
  DEPS mdle::geometry nlohmann_json::nlohmann_json)
