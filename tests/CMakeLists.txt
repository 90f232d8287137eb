find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# One test executable per module; every test file in the module's folder is
# part of it. Test data lives in tests/data and is found through HRAD_TEST_DATA.
function(hrad_module_tests module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main hrad_warnings)
  target_compile_definitions(test_${module} PRIVATE
    HRAD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    HRAD_SCENES="${PROJECT_SOURCE_DIR}/experiments/scenes"
    HRAD_CLI="${PROJECT_BINARY_DIR}/bin/hrad")
  gtest_discover_tests(test_${module} PROPERTIES LABELS "unit;${module}" DISCOVERY_TIMEOUT 60)
endfunction()

hrad_module_tests(core hrad::core)
hrad_module_tests(solvers hrad::solvers hrad::core)
hrad_module_tests(hierarchy hrad::hierarchy hrad::solvers hrad::core)
hrad_module_tests(discontinuity hrad::discontinuity hrad::core)
hrad_module_tests(cli hrad::core)
if(TARGET test_cli AND TARGET hrad)
  add_dependencies(test_cli hrad)
endif()

# The experiments' quick figure set runs the CLI and the figure-data tools.
if(TARGET hrad AND TARGET hrad_convergence AND TARGET hrad_hemicube_error)
  add_subdirectory(experiments)
endif()
