# libFuzzer targets: tests/fuzz/fuzz_<name>.cc -> fuzz_<name>, seeded from
# tests/fuzz/corpus/<name>/ (see scripts/fuzz.sh). Each links only the
# libraries it exercises, so a target builds without the rest of mdle.
set(MDLE_FUZZ_TARGETS
  "fuzz_expression:automata"
  "fuzz_program:automata"
  "fuzz_case:automata,geometry"
  "fuzz_disks:automata,geometry"
  "fuzz_cert:automata,geometry,verify"
  "fuzz_exec_verify:automata,geometry,verify"
  "fuzz_optimise:automata,geometry,optimise")
foreach(entry ${MDLE_FUZZ_TARGETS})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 libs)
  string(REPLACE "," ";" libs ${libs})
  set(deps "")
  set(missing OFF)
  foreach(lib ${libs})
    if(TARGET mdle_${lib})
      list(APPEND deps mdle::${lib})
    else()
      set(missing ON)
    endif()
  endforeach()
  if(missing)
    message(STATUS "fuzz: ${name} skipped (needs ${libs})")
    continue()
  endif()
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cc)
  target_link_libraries(${name} PRIVATE ${deps})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
