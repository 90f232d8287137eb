# libFuzzer targets (clang only): cmake -DHRAD_FUZZ=ON with CXX=clang++.
foreach(target fuzz_obj fuzz_scene_file)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE hrad::core)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${target} PRIVATE
    HRAD_TEST_DATA="${PROJECT_SOURCE_DIR}/tests/data"
    HRAD_SCENES="${PROJECT_SOURCE_DIR}/experiments/scenes")
endforeach()
