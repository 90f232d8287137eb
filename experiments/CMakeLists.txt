add_subdirectory(evaluation)
add_subdirectory(methods)

# `hrad solve` with the method registry, the runners and the option
# declarations: shared by the `hrad` executable and the Python module.
set(HRAD_SOLVE_SOURCES method_reference.cpp options.cpp option_fields.cpp solution_image.cpp
  solve.cpp texture_output.cpp)
list(TRANSFORM HRAD_SOLVE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/cli/)
add_library(hrad_solve STATIC ${HRAD_SOLVE_SOURCES})
target_include_directories(hrad_solve PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(hrad_solve PUBLIC hrad::core hrad::solvers hrad::methods hrad::evaluation
  CLI11::CLI11 PRIVATE hrad_warnings)
target_compile_definitions(hrad_solve PRIVATE HRAD_VERSION="${PROJECT_VERSION}")

file(GLOB HRAD_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
list(REMOVE_ITEM HRAD_CLI_SOURCES ${HRAD_SOLVE_SOURCES})
add_executable(hrad ${HRAD_CLI_SOURCES})
target_link_libraries(hrad PRIVATE hrad_solve hrad_warnings)
target_compile_definitions(hrad PRIVATE HRAD_VERSION="${PROJECT_VERSION}")

if(HRAD_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED CONFIG)
  file(GLOB HRAD_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(HRAD_BENCH_SOURCES)
    add_executable(hrad_bench ${HRAD_BENCH_SOURCES})
    target_link_libraries(hrad_bench PRIVATE hrad::core hrad::solvers hrad::hierarchy
      hrad::discontinuity hrad::methods benchmark::benchmark hrad_warnings)
  endif()
endif()

# Small programs that produce the data of the figures that `hrad` has no
# subcommand for (experiments/figures.py runs them).
add_executable(hrad_convergence ${CMAKE_CURRENT_SOURCE_DIR}/tools/convergence.cpp)
target_link_libraries(hrad_convergence PRIVATE hrad::core hrad::solvers hrad::evaluation CLI11::CLI11
  hrad_warnings)
add_executable(hrad_hemicube_error ${CMAKE_CURRENT_SOURCE_DIR}/tools/hemicube_error.cpp)
target_link_libraries(hrad_hemicube_error PRIVATE hrad::core CLI11::CLI11 hrad_warnings)

# The Python module `hrad` (build/python/hrad), unless sanitised or fuzzed:
# an instrumented extension does not load into an uninstrumented python3.
if(NOT HRAD_SANITIZE AND NOT HRAD_FUZZ)
  add_subdirectory(python)
endif()
