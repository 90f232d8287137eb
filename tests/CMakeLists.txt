find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

# The debug-asan preset runs the tests labelled "sanitize": every test of
# these modules except those matching HRAD_SANITIZE_SKIP (gtest patterns),
# which take minutes in a Debug build under AddressSanitizer and whose code
# smaller sanitize tests also run; all others are labelled "unit" and run in
# the release preset. (One label per test: gtest_discover_tests of CMake 3.25
# splits a list of labels into separate properties.)
set(HRAD_SANITIZE_MODULES core solvers hierarchy discontinuity)
set(HRAD_SANITIZE_SKIP
  "*Cornell*" "*FurnishedRoom*" "*Hierarchical*" "*Furnace*" "*LinkScaling*" "*Stress*"
  "*AtEqualLinks*" "*TrivialBound*" "*CoefficientOracle.Converges*"
  "*CoefficientOracle.Identical*" "*CoefficientOracle.EstimateTracks*"
  # Against path tracing (8192 paths a point); the same contact-split solve
  # is ContactSplit.TheFloorUnderTheBoxIsHiddenAndEnergyBalances, the path
  # tracer PathReference.DirectLightMatchesLambert and its neighbours.
  "ContactSplit.*MatchPathTracing" "ContactSplit.TheDefaultsHaveNoGlobalBias"
  # 4000 trials against a 4-million-sample Monte Carlo factor; both
  # estimators run in VisibleFractionByDifference.ClampsAndFallsBackToTheRatio
  # and KernelWeightedVisibleFraction.GivesTheOccludedFormFactor.
  "VisibleFractionByDifference.IsUnbiased*"
  # Builds over offices of up to 10^5 polygons to fit n log n; the same
  # build runs in ClusterBvh.EveryPatchInOneLeafAndBoxesNest and in every
  # clustered solve (Clustering.*) over smaller rooms.
  "ClusterBvh.BuildWorkGrowsAsNLogN"
  # Cornell solves at four epsilons, clustered and not, for the difference to
  # shrink; clustered solves run in Clustering.BitIdenticalAcrossThreads,
  # Clustering.SolvesWhatTheInitialLinkLimitRefuses and their neighbours.
  "Clustering.ConvergesToTheUnclusteredSolution")
list(JOIN HRAD_SANITIZE_SKIP ":" HRAD_SANITIZE_SKIP)

# Tests of a module that share a costly fixture of their process run as one
# CTest test (gtest's output names any that fail): the four Cornell accuracy
# checks against the fine uniform reference (tests/methods/
# test_cornell_accuracy.cpp) compute that reference (about 3,000 elements,
# 20 s of CPU) once instead of once each.
set(HRAD_ONE_PROCESS_NAME_methods CornellAccuracy.AgainstTheUniformReference)
set(HRAD_ONE_PROCESS_methods "CornellAccuracy.ConvergesAsEpsilonFalls:CornellAccuracy.DefaultsAreUnderTwoPercent:CornellAccuracy.BoundsHoldTheReference:CornellAccuracy.ConservativeBoundsHoldTheReferences")

# One test executable per module; every test file in the module's folder is
# part of it. Test data lives in tests/data and is found through HRAD_TEST_DATA.
function(hrad_module_tests module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${module} ${sources})
  target_link_libraries(test_${module} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main hrad_warnings)
  # The test programs' own code (test bodies, gtest's and JSON's templates)
  # compiles at -O1 in the optimised builds: -O3 took 16-103% more CPU a
  # file (56% more over the four measured), and the tests spend their
  # time in the libraries, which keep the build type's flags.
  target_compile_options(test_${module} PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O1>)
  target_compile_definitions(test_${module} PRIVATE
    HRAD_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    HRAD_SCENES="${PROJECT_SOURCE_DIR}/experiments/scenes"
    HRAD_CLI="${PROJECT_BINARY_DIR}/bin/hrad")
  if(module IN_LIST HRAD_SANITIZE_MODULES)
    gtest_discover_tests(test_${module} TEST_FILTER "-${HRAD_SANITIZE_SKIP}"
      PROPERTIES LABELS sanitize DISCOVERY_TIMEOUT 60)
    gtest_discover_tests(test_${module} TEST_FILTER "${HRAD_SANITIZE_SKIP}"
      PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  elseif(DEFINED HRAD_ONE_PROCESS_${module})
    gtest_discover_tests(test_${module} TEST_FILTER "-${HRAD_ONE_PROCESS_${module}}"
      PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
    add_test(NAME ${HRAD_ONE_PROCESS_NAME_${module}}
      COMMAND test_${module} --gtest_filter=${HRAD_ONE_PROCESS_${module}})
    set_tests_properties(${HRAD_ONE_PROCESS_NAME_${module}} PROPERTIES LABELS unit COST 100)
  else()
    gtest_discover_tests(test_${module} PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

hrad_module_tests(core hrad::core)
target_link_libraries(test_core PRIVATE assimp::assimp)  # test_assimp.cpp asks Assimp what it reads
target_link_libraries(test_core PRIVATE TinyGLTF::TinyGLTF)  # test_textured_export.cpp reloads the glTF
hrad_module_tests(solvers hrad::solvers hrad::core)
hrad_module_tests(hierarchy hrad::hierarchy hrad::solvers hrad::evaluation hrad::core)
hrad_module_tests(discontinuity hrad::discontinuity hrad::hierarchy hrad::core)
hrad_module_tests(methods hrad::methods hrad::evaluation hrad::core)
hrad_module_tests(evaluation hrad::evaluation hrad::core)
hrad_module_tests(cli hrad::core)
if(TARGET test_cli AND TARGET hrad)
  add_dependencies(test_cli hrad)
endif()

# The Python module's tests (experiments/python).
if(TARGET hrad_python AND TARGET hrad)
  add_subdirectory(python)
endif()

# The experiments' quick figure set runs the CLI and the figure-data tools.
if(TARGET hrad AND TARGET hrad_convergence AND TARGET hrad_hemicube_error)
  add_subdirectory(experiments)
endif()
