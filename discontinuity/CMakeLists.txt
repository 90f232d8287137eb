# CGAL stays inside this library's translation units: they compile slowly and
# need -frounding-math.
file(GLOB HRAD_DM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hrad_discontinuity ${HRAD_DM_SOURCES})
add_library(hrad::discontinuity ALIAS hrad_discontinuity)
target_include_directories(hrad_discontinuity PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(hrad_discontinuity PRIVATE -frounding-math)
target_link_libraries(hrad_discontinuity PUBLIC hrad::core PRIVATE CGAL::CGAL hrad_warnings)
