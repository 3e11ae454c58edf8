find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(NLopt REQUIRED)
# Ipopt and NLopt headers are confined to backends.cc.
file(GLOB MDLE_OPTIMISE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
set(MDLE_OPTIMISE_PUBLIC mdle::automata)
if(TARGET mdle_geometry)
  list(APPEND MDLE_OPTIMISE_PUBLIC mdle::geometry)
endif()
mdle_library(optimise
  SOURCES ${MDLE_OPTIMISE_SOURCES}
  PUBLIC_DEPS ${MDLE_OPTIMISE_PUBLIC}
  PRIVATE_DEPS PkgConfig::IPOPT NLopt::nlopt)
