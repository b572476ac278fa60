# The Python module (python/optimark: the package; optimark_module.cpp: its extension
# optimark._optimark). Built into ${CMAKE_BINARY_DIR}/python, importable with
#   PYTHONPATH=build/python python3 -c "import optimark"
# and tested by pytest (python/tests, label python) through ctest.
# NO_EXTRAS: no link-time optimisation. LTO re-decides inlining across the module, and with
# it where GCC fuses multiply-adds, so the stabilisation's last bits (and a threshold printed
# from them) differed from the tool's; without it the module's numbers are the tool's, byte
# for byte (python/tests/test_layout.py), and the link is a minute shorter.
pybind11_add_module(optimark_python MODULE NO_EXTRAS optimark_module.cpp archive_module.cpp)
set_target_properties(optimark_python PROPERTIES OUTPUT_NAME _optimark
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python/optimark)
target_link_libraries(optimark_python PRIVATE optimark::optimark optimark_dev_flags optimark_viewer_assets
                      optimark_svd_instance nlohmann_json::nlohmann_json)
# pybind11's own headers trip -Wpedantic in GCC 12; the module's code is ours, its warnings on.
target_compile_options(optimark_python PRIVATE -Wno-pedantic)

file(GLOB _py_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/optimark/*.py)
foreach(f ${_py_sources})
  get_filename_component(_name ${f} NAME)
  configure_file(${f} ${CMAKE_BINARY_DIR}/python/optimark/${_name} COPYONLY)
endforeach()

if(OPTIMARK_BUILD_TESTS)
  get_filename_component(_shared "${PROJECT_SOURCE_DIR}/../shared" ABSOLUTE)
  add_test(NAME python.pytest
    COMMAND ${Python3_EXECUTABLE} -m pytest -q -rs -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set(_env "PYTHONPATH=${CMAKE_BINARY_DIR}/python;OPTIMARK_SHARED_DIR=${_shared}")
  set_tests_properties(python.pytest PROPERTIES LABELS python TIMEOUT 900 COST 60
    ENVIRONMENT "${_env};OPTIMARK_CLI=$<TARGET_FILE:optimark_cli>")
  # The example script, quick: RMSE against K on a real take (skips without the data).
  add_test(NAME python.example_rmse_vs_k
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/rmse_vs_k.py
            --counts 4,8 --out ${CMAKE_CURRENT_BINARY_DIR}/rmse_vs_k)
  set_tests_properties(python.example_rmse_vs_k PROPERTIES LABELS python ENVIRONMENT "${_env}")
  # The Python benchmark's smoke run (its timings are not tests).
  add_test(NAME python.bench_correlation_smoke
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/benchmarks/python/correlation.py --smoke)
  set_tests_properties(python.bench_correlation_smoke PROPERTIES LABELS "python;benchmarks" ENVIRONMENT "${_env}")
  # The archive's scaling benchmark, smoke run (4 tiny captures through 1- and 2-worker
  # LocalClusters on loopback, started and stopped by the script).
  add_test(NAME python.bench_archive_smoke
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/benchmarks/python/archive_scaling.py --smoke
            --folder ${CMAKE_CURRENT_BINARY_DIR}/archive_bench)
  set_tests_properties(python.bench_archive_smoke PROPERTIES LABELS "python;benchmarks" ENVIRONMENT "${_env}")
  # `pip install --no-build-isolation .` in a fresh venv, then import without PYTHONPATH
  # (tests/packaging/pip_install.py). Label packaging: not in the sanitizer stage.
  add_test(NAME packaging.pip_install
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/packaging/pip_install.py ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/pip_venv)
  # COST: it starts first on a fresh clone (tests/packaging/CMakeLists.txt). In a build that
  # scripts/setup configured, ccache gives it build/'s objects (about 9 s); without them it
  # compiles the module again and is the longest test (206-260 s).
  set_tests_properties(packaging.pip_install PROPERTIES LABELS "packaging;python" TIMEOUT 1200 COST 200
    SKIP_REGULAR_EXPRESSION "SKIPPED: " ENVIRONMENT "OPTIMARK_CLI=$<TARGET_FILE:optimark_cli>")
  # The viewer benchmark's smoke run (page size and load time in headless Chromium; skipped
  # with the reason printed where Chromium or Selenium is missing).
  add_test(NAME python.bench_viewer_smoke
    COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/benchmarks/viewer/viewer_load.py --smoke)
  set_tests_properties(python.bench_viewer_smoke PROPERTIES LABELS "python;benchmarks;viewer" SKIP_REGULAR_EXPRESSION "SKIPPED: "
    ENVIRONMENT "${_env};OPTIMARK_CLI=$<TARGET_FILE:optimark_cli>")

endif()
