# Small programs that use mdle as a library; built with the tests and run by ctest.
if(TARGET mdle_optimise AND TARGET mdle_verify)
  add_executable(optimise_scaling optimise_scaling.cc)
  target_link_libraries(optimise_scaling PRIVATE mdle::optimise mdle::verify mdle::automata)
  target_compile_definitions(optimise_scaling PRIVATE
    MDLE_EXAMPLE_PLAN="${CMAKE_CURRENT_SOURCE_DIR}/turn_straight.mdle")
  add_test(NAME example_optimise_scaling COMMAND optimise_scaling)
endif()
