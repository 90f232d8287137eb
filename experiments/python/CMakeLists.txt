# The Python module `hrad`: a package folder build/python/hrad holding the
# compiled extension (_hrad) and __init__.py, so that
#   PYTHONPATH=build/python python3 -c "import hrad"
# works from the build tree. Needs python3-dev and pybind11-dev.
if(EXISTS /usr/bin/python3 AND NOT Python3_EXECUTABLE)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG)
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "hrad: no Python module (needs python3-dev and pybind11-dev)")
  return()
endif()

# A shared module holds the static libraries' code: compile it position
# independent (hrad_core is already, through its dependencies).
set_target_properties(hrad_core hrad_solvers hrad_hierarchy hrad_discontinuity hrad_evaluation
  hrad_methods hrad_solve PROPERTIES POSITION_INDEPENDENT_CODE ON)

set(HRAD_PYTHON_PACKAGE ${PROJECT_BINARY_DIR}/python/hrad)
file(GLOB HRAD_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(hrad_python MODULE NO_EXTRAS ${HRAD_PYTHON_SOURCES})
target_link_libraries(hrad_python PRIVATE hrad_solve hrad_warnings)
# The libraries' symbols stay inside the module.
target_link_options(hrad_python PRIVATE -Wl,--exclude-libs,ALL)
target_compile_definitions(hrad_python PRIVATE HRAD_VERSION="${PROJECT_VERSION}")
set_target_properties(hrad_python PROPERTIES OUTPUT_NAME _hrad
  LIBRARY_OUTPUT_DIRECTORY ${HRAD_PYTHON_PACKAGE})
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/hrad/__init__.py ${HRAD_PYTHON_PACKAGE}/__init__.py
  COPYONLY)
