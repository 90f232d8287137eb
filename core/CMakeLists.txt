file(GLOB HRAD_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hrad_core ${HRAD_CORE_SOURCES})
add_library(hrad::core ALIAS hrad_core)
target_include_directories(hrad_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(hrad_core PUBLIC GLM_FORCE_XYZW_ONLY
  PRIVATE HRAD_VERSION="${PROJECT_VERSION}")
target_link_libraries(hrad_core
  PUBLIC glm::glm fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json TBB::tbb
  PRIVATE hrad_warnings embree OpenMeshCore tomlplusplus::tomlplusplus
          OpenEXR::OpenEXR assimp::assimp ${VTK_LIBRARIES})
target_include_directories(hrad_core PRIVATE /usr/include/stb)
set_target_properties(hrad_core PROPERTIES POSITION_INDEPENDENT_CODE ON)

# The built-in Cornell box is the shipped OBJ+MTL, embedded at build time so
# that there is one source of truth for its geometry.
file(READ ${PROJECT_SOURCE_DIR}/experiments/scenes/cornell_box.obj HRAD_CORNELL_OBJ)
file(READ ${PROJECT_SOURCE_DIR}/experiments/scenes/cornell_box.mtl HRAD_CORNELL_MTL)
configure_file(src/cornell_data.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/cornell_data.cpp @ONLY)
target_sources(hrad_core PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/cornell_data.cpp)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/experiments/scenes/cornell_box.obj
  ${PROJECT_SOURCE_DIR}/experiments/scenes/cornell_box.mtl)
