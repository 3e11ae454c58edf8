file(GLOB MDLE_AUTOMATA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
mdle_library(automata
  SOURCES ${MDLE_AUTOMATA_SOURCES}
  PUBLIC_DEPS Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE_DEPS Boost::boost)
