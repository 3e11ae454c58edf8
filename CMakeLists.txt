cmake_minimum_required(VERSION 3.20)
project(mdle VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "MDLe: the Motion Description Language for nonholonomic robots")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(BUILD_SHARED_LIBS "Build shared libraries" ON)
option(MDLE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MDLE_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(MDLE_BUILD_PEERS "Build the OMPL peer comparison (needs libompl-dev)" OFF)
option(MDLE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MDLE_FUZZ "Build the libFuzzer targets in tests/fuzz (needs clang)" OFF)
option(MDLE_BUILD_PYTHON "Build the Python package mdle (python/; needs pybind11-dev python3-dev python3-numpy)" OFF)

if(MDLE_SANITIZE OR MDLE_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(MDLE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(GNUInstallDirs)
# Relative, so an install under any --prefix (or a moved tree) finds its own
# libraries: the binaries look in ../lib, the libraries beside themselves.
file(RELATIVE_PATH _mdle_bin_to_lib "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_INSTALL_RPATH "$ORIGIN/${_mdle_bin_to_lib};$ORIGIN")
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)

# mdle_library(NAME SOURCES... DEPS...): one CMake library per folder, aliased mdle::NAME.
function(mdle_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(mdle_${name} ${ARG_SOURCES})
  add_library(mdle::${name} ALIAS mdle_${name})
  set_target_properties(mdle_${name} PROPERTIES OUTPUT_NAME mdle_${name} EXPORT_NAME ${name})
  target_include_directories(mdle_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/mdle>)
  target_link_libraries(mdle_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  target_compile_options(mdle_${name} PRIVATE -Wall -Wextra)
  install(TARGETS mdle_${name} EXPORT mdleTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  file(GLOB headers RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/mdle/${name})
endfunction()

set(MDLE_CASES_DIR ${PROJECT_SOURCE_DIR}/cases)

foreach(dir automata geometry optimise verify planner cli)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

if(MDLE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
  if(EXISTS ${PROJECT_SOURCE_DIR}/examples/CMakeLists.txt)
    add_subdirectory(examples)
  endif()
endif()
if(MDLE_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
# The Python package (docs/PYTHON.md); not under the sanitizers, whose
# runtime the interpreter does not load.
if(MDLE_BUILD_PYTHON AND (MDLE_SANITIZE OR MDLE_FUZZ))
  message(STATUS "MDLE_BUILD_PYTHON is ignored with MDLE_SANITIZE or MDLE_FUZZ")
elseif(MDLE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(MDLE_BUILD_BENCH AND EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# Exported package: find_package(mdle) then target_link_libraries(app mdle::automata).
include(CMakePackageConfigHelpers)
install(EXPORT mdleTargets NAMESPACE mdle:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mdle)
configure_package_config_file(cmake/mdleConfig.cmake.in ${PROJECT_BINARY_DIR}/mdleConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mdle)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mdleConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mdleConfig.cmake ${PROJECT_BINARY_DIR}/mdleConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mdle)
# The built-in models' declarations and the example models (docs/LANGUAGE.md, Declared models).
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mdle/models FILES_MATCHING PATTERN "*.mdle")
install(DIRECTORY cases/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mdle/models/examples
  FILES_MATCHING PATTERN "*.mdle")
