file(GLOB MDLE_PLANNER_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
mdle_test(mdle_planner_tests SOURCES ${MDLE_PLANNER_TEST_SOURCES} DEPS mdle::planner mdle::simulate)
# The wall test reads the planner library's undefined symbols and its sources.
target_compile_definitions(mdle_planner_tests PRIVATE
  MDLE_PLANNER_LIBRARY="$<TARGET_FILE:mdle_planner>"
  MDLE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
