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

# The Snakemake workflow as a dry run (the DAG and the jobs it would run),
# where snakemake is installed; skipped otherwise (exit code 77).
add_test(NAME experiments.snakemake_dry_run
  COMMAND sh -c "command -v snakemake >/dev/null || exit 77; \
cd '${PROJECT_SOURCE_DIR}' && snakemake -s experiments/Snakefile -n --cores 2 \
--directory '${PROJECT_BINARY_DIR}/snakemake-dry' \
--config quick=1 build='${PROJECT_BINARY_DIR}' out=figures results=results")
set_tests_properties(experiments.snakemake_dry_run PROPERTIES
  LABELS experiments
  SKIP_RETURN_CODE 77
  TIMEOUT 120)
