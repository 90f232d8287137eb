# The quick figure set (experiments/figures.py quick --quick) as one CTest
# test: every figure file written, the CSV columns, the error falling with
# refinement. Needs Debian's python3 with python3-matplotlib, python3-numpy and
# python3-vtk9 (.ci/install-deps).
add_test(NAME experiments.quick_figures
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_quick_figures.py
          ${PROJECT_BINARY_DIR}/experiments-quick)
set_tests_properties(experiments.quick_figures PROPERTIES
  LABELS experiments
  ENVIRONMENT "HRAD_BUILD=${PROJECT_BINARY_DIR};MPLBACKEND=Agg"
  TIMEOUT 900)

# Bad sweep files give one-line errors; sweep references follow scene content.
add_test(NAME experiments.sweep_inputs
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_sweep_inputs.py
          ${PROJECT_BINARY_DIR}/experiments-sweep-inputs)
set_tests_properties(experiments.sweep_inputs PROPERTIES
  LABELS experiments
  ENVIRONMENT "HRAD_BUILD=${PROJECT_BINARY_DIR}"
  TIMEOUT 300)

# The Snakemake workflow by dry runs, where snakemake is installed (skipped
# otherwise, exit code 77): the quick set from --config quick=1 alone, the
# references as jobs of their own, and the reruns after touching the binary,
# a script or a source (on a copy of the workflow with stand-in files).
add_test(NAME experiments.snakemake_dry_run
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_snakemake.py
          ${PROJECT_BINARY_DIR}/snakemake-dry ${PROJECT_BINARY_DIR})
set_tests_properties(experiments.snakemake_dry_run PROPERTIES
  LABELS experiments
  SKIP_RETURN_CODE 77
  TIMEOUT 300)
