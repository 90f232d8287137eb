# libFuzzer targets (clang only): cmake -DHRAD_FUZZ=ON with CXX=clang++.
# How to build, seed and run them: tests/fuzz/README.md.

# hrad_fuzz_target(NAME LIBRARY): NAME.cpp with the libFuzzer driver.
function(hrad_fuzz_target target library)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE ${library})
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${target} PRIVATE
    HRAD_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    HRAD_SCENES="${PROJECT_SOURCE_DIR}/experiments/scenes")
endfunction()

foreach(target fuzz_obj fuzz_scene_file fuzz_pfm)
  hrad_fuzz_target(${target} hrad::core)
endforeach()
# The point CSV reader with its two sources of the evaluation library, so
# that the target waits for no mesher or CLI.
hrad_fuzz_target(fuzz_points_csv hrad::solvers)
target_sources(fuzz_points_csv PRIVATE ${PROJECT_SOURCE_DIR}/experiments/evaluation/src/csv.cpp
  ${PROJECT_SOURCE_DIR}/experiments/evaluation/src/reference_points.cpp)
target_include_directories(fuzz_points_csv PRIVATE
  $<TARGET_PROPERTY:hrad::evaluation,INTERFACE_INCLUDE_DIRECTORIES>)
# The [options] reader needs the method table of experiments/cli, so the
# target links the CLI's sources without main() (and the methods behind them).
file(GLOB HRAD_FUZZ_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/experiments/cli/*.cpp)
list(FILTER HRAD_FUZZ_CLI_SOURCES EXCLUDE REGEX "/main\\.cpp$")
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
add_library(hrad_fuzz_cli STATIC ${HRAD_FUZZ_CLI_SOURCES})
target_include_directories(hrad_fuzz_cli PUBLIC ${PROJECT_SOURCE_DIR}/experiments/cli)
target_link_libraries(hrad_fuzz_cli PUBLIC hrad::core hrad::evaluation hrad::methods CLI11::CLI11
  OpenSSL::Crypto)
target_compile_definitions(hrad_fuzz_cli PRIVATE HRAD_VERSION="${PROJECT_VERSION}")
hrad_fuzz_target(fuzz_scene_options hrad_fuzz_cli)
target_sources(fuzz_scene_options PRIVATE fuzz_cli_main_stubs.cpp)
