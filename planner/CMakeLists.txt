# The reactive planner (paper section 3). Optional libraries join when their
# targets exist, each announced by a compile definition.
file(GLOB MDLE_PLANNER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
# simulate.cc is the world's side (it reads obstacles): its own library, so
# the planner library links nothing that does (tests/planner/wall_test.cc).
list(REMOVE_ITEM MDLE_PLANNER_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/simulate.cc)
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

add_library(mdle_simulate simulate.cc)
add_library(mdle::simulate ALIAS mdle_simulate)
set_target_properties(mdle_simulate PROPERTIES OUTPUT_NAME mdle_simulate EXPORT_NAME simulate)
target_include_directories(mdle_simulate PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/mdle>)
target_link_libraries(mdle_simulate PUBLIC mdle::planner mdle::geometry)
target_compile_options(mdle_simulate PRIVATE -Wall -Wextra)
install(TARGETS mdle_simulate EXPORT mdleTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
