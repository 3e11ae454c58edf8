find_package(CGAL REQUIRED)
# CGAL headers are confined to a few .cc files (kernel.h is included only by them).
file(GLOB MDLE_GEOMETRY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
mdle_library(geometry
  SOURCES ${MDLE_GEOMETRY_SOURCES}
  PUBLIC_DEPS mdle::automata Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS CGAL::CGAL gmp mpfr)
