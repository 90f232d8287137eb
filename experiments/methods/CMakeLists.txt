# Running a method by name: the registry of `--method` (name, declared
# options, solve, one observer type) and the methods that compose several
# modules (hierarchical-dm: the hierarchy on discontinuity/'s mesh). Above
# solvers, hierarchy and discontinuity, below the CLI, which only parses and
# prints.
file(GLOB HRAD_METHODS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hrad_methods ${HRAD_METHODS_SOURCES})
add_library(hrad::methods ALIAS hrad_methods)
target_include_directories(hrad_methods PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(hrad_methods PUBLIC hrad::core hrad::solvers hrad::hierarchy
  hrad::discontinuity PRIVATE hrad_warnings)
