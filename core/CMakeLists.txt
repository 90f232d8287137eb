file(GLOB HRAD_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hrad_core ${HRAD_CORE_SOURCES})
add_library(hrad::core ALIAS hrad_core)
target_include_directories(hrad_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_definitions(hrad_core PUBLIC GLM_FORCE_XYZW_ONLY
  PRIVATE HRAD_VERSION="${PROJECT_VERSION}")
target_link_libraries(hrad_core
  PUBLIC glm::glm fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json TBB::tbb
  PRIVATE hrad_warnings embree OpenMeshCore tomlplusplus::tomlplusplus
          OpenEXR::OpenEXR assimp::assimp TinyGLTF::TinyGLTF ${VTK_LIBRARIES})
target_include_directories(hrad_core PRIVATE /usr/include/stb)
# xsimd is header-only; Debian's target also asks for xtl, which it does not need.
get_target_property(HRAD_XSIMD_INCLUDE xsimd INTERFACE_INCLUDE_DIRECTORIES)
target_include_directories(hrad_core SYSTEM PRIVATE ${HRAD_XSIMD_INCLUDE})
# Lambert's SIMD kernel: an AVX2 build of it beside the SSE2 one, chosen at
# run time. No FMA contraction, so both round alike (lambert_kernel.h).
set_source_files_properties(src/lambert_kernel.cpp src/lambert_kernel_avx2.cpp
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64")
  set_source_files_properties(src/lambert_kernel_avx2.cpp
    PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-mavx2")
  set_source_files_properties(src/lambert_kernel.cpp
    PROPERTIES COMPILE_DEFINITIONS HRAD_LAMBERT_AVX2)
endif()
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
