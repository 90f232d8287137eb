# CGAL stays inside this library's translation units: they compile slowly and
# need -frounding-math.
file(GLOB HRAD_DM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(NOT HRAD_DM_SOURCES)
  # Nothing compiled yet: a header-only target keeps the layout whole.
  add_library(hrad_discontinuity INTERFACE)
  target_include_directories(hrad_discontinuity INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(hrad_discontinuity INTERFACE hrad::core)
  add_library(hrad::discontinuity ALIAS hrad_discontinuity)
  return()
endif()
add_library(hrad_discontinuity ${HRAD_DM_SOURCES})
add_library(hrad::discontinuity ALIAS hrad_discontinuity)
target_include_directories(hrad_discontinuity PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(hrad_discontinuity PRIVATE -frounding-math)
target_link_libraries(hrad_discontinuity PUBLIC hrad::core PRIVATE CGAL::CGAL hrad_warnings)
