# Small programs that use mdle as a library; built with the tests and run by ctest.
if(TARGET mdle_optimise)
  add_executable(optimise_scaling optimise_scaling.cc)
  target_link_libraries(optimise_scaling PRIVATE mdle::optimise mdle::automata)
  add_test(NAME example_optimise_scaling COMMAND optimise_scaling)
endif()
