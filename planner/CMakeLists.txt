# The reactive planner (paper section 3). Optional libraries join when their
# targets exist, each announced by a compile definition.
file(GLOB MDLE_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
set(MDLE_PLANNER_DEPS mdle::automata mdle::geometry)
set(MDLE_PLANNER_DEFS "")
set(MDLE_PLANNER_OPTIONAL "optimise;verify" CACHE STRING "Optional libraries the planner uses when their targets exist")
foreach(lib ${MDLE_PLANNER_OPTIONAL})
  if(TARGET mdle_${lib})
    list(APPEND MDLE_PLANNER_DEPS mdle::${lib})
    string(TOUPPER ${lib} LIB)
    list(APPEND MDLE_PLANNER_DEFS MDLE_PLANNER_HAS_${LIB}=1)
  endif()
endforeach()
mdle_library(planner
  SOURCES ${MDLE_PLANNER_SOURCES}
  PUBLIC_DEPS ${MDLE_PLANNER_DEPS})
target_compile_definitions(mdle_planner PRIVATE ${MDLE_PLANNER_DEFS})
