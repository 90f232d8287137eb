# Judging a solution: error norms, image error, reference points and their
# CSV files, errors near shadow boundaries, and the on-disk cache of meshed
# reference solutions. Above the solvers and the discontinuity mesher, below
# the CLI; it runs no method itself (the cache is handed a solve function).
file(GLOB HRAD_EVALUATION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(hrad_evaluation ${HRAD_EVALUATION_SOURCES})
add_library(hrad::evaluation ALIAS hrad_evaluation)
target_include_directories(hrad_evaluation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# OpenSSL's SHA-256 keys and checks the cache of reference solutions.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(hrad_evaluation PUBLIC hrad::core hrad::solvers
  PRIVATE hrad::discontinuity OpenSSL::Crypto hrad_warnings)
target_compile_definitions(hrad_evaluation PRIVATE HRAD_VERSION="${PROJECT_VERSION}")
