# The Python package `mdle`: the `_mdle` extension (pybind11) over the
# libraries, and the pure-Python modules beside it. In the build tree it is
# importable with PYTHONPATH=<build>/python; `cmake --install` puts it in
# Debian's dist-packages layout (MDLE_PYTHON_INSTALL_DIR).
find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(MDLE_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where cmake --install puts the mdle package, relative to the prefix")
set(mdle_package_dir ${PROJECT_BINARY_DIR}/python/mdle)

pybind11_add_module(_mdle MODULE NO_EXTRAS src/module.cc src/program.cc src/world.cc src/verify.cc)
target_include_directories(_mdle PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(_mdle PRIVATE mdle::automata mdle::geometry mdle::optimise mdle::verify mdle::planner mdle::simulate
                                    nlohmann_json::nlohmann_json)
target_compile_options(_mdle PRIVATE -Wall -Wextra)
# Installed, the extension finds mdle's libraries relative to itself, so
# `cmake --install --prefix DIR` works wherever DIR is.
file(RELATIVE_PATH mdle_python_to_lib /prefix/${MDLE_PYTHON_INSTALL_DIR}/mdle /prefix/${CMAKE_INSTALL_LIBDIR})
set_target_properties(_mdle PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${mdle_package_dir}
                      INSTALL_RPATH "$ORIGIN/${mdle_python_to_lib};${CMAKE_INSTALL_RPATH}")

# The pure-Python files, copied into the build tree's package (editing one
# re-runs CMake's copy).
file(GLOB mdle_python_files RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/mdle CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/mdle/*.py ${CMAKE_CURRENT_SOURCE_DIR}/mdle/*.pyi
     ${CMAKE_CURRENT_SOURCE_DIR}/mdle/py.typed)
foreach(f ${mdle_python_files})
  configure_file(mdle/${f} ${mdle_package_dir}/${f} COPYONLY)
endforeach()

install(TARGETS _mdle LIBRARY DESTINATION ${MDLE_PYTHON_INSTALL_DIR}/mdle)
install(DIRECTORY mdle/ DESTINATION ${MDLE_PYTHON_INSTALL_DIR}/mdle
        FILES_MATCHING PATTERN "*.py" PATTERN "*.pyi" PATTERN "py.typed" PATTERN "__pycache__" EXCLUDE)

if(MDLE_BUILD_TESTS)
  # pytest, with the build tree's package and command; data from cases/.
  set(mdle_pytest_env
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python"
    "MDLE_CLI=$<TARGET_FILE:mdle_cli>"
    "MDLE_CASES_DIR=${MDLE_CASES_DIR}"
    "MPLBACKEND=Agg"
    "PYTHONDONTWRITEBYTECODE=1")
  foreach(t api campaign)
    add_test(NAME python.${t}
             COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${t}.py
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(python.${t} PROPERTIES ENVIRONMENT "${mdle_pytest_env}" TIMEOUT 300)
  endforeach()
  add_test(NAME python.quickstart
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/quickstart.py
                   --out ${CMAKE_CURRENT_BINARY_DIR}/quickstart.png
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python.quickstart PROPERTIES ENVIRONMENT "${mdle_pytest_env}" TIMEOUT 300)
endif()
