# The Python API's tests (unittest) and the notebook example as a headless
# script, run against build/python with Debian's python3 (python3-numpy,
# python3-matplotlib, python3-vtk9 of .ci/install-deps).
set(HRAD_PYTHON_ENV "PYTHONPATH=${PROJECT_BINARY_DIR}/python;HRAD_CLI=${PROJECT_BINARY_DIR}/bin/hrad;HRAD_SOURCE=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg")
add_test(NAME python.api
  COMMAND /usr/bin/python3 -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR} -p "test_*.py" -v)
set_tests_properties(python.api PROPERTIES LABELS python ENVIRONMENT "${HRAD_PYTHON_ENV}"
  TIMEOUT 900)
add_test(NAME python.notebook_example
  COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/experiments/notebooks/hierarchical_meshes.py
          ${PROJECT_BINARY_DIR}/notebook-example)
set_tests_properties(python.notebook_example PROPERTIES LABELS python
  ENVIRONMENT "${HRAD_PYTHON_ENV}" TIMEOUT 900)
