# The Python module `tmtrack` (pybind11), built against the system interpreter /usr/bin/python3: Debian's numpy and
# cv2 import only there, and another python3 (pyenv, a venv) may come first on PATH. Override with
# -DPython_EXECUTABLE=... . The module lands in build/python/: PYTHONPATH=build/python /usr/bin/python3.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the tmtrack module is built for")
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG REQUIRED)

# NO_EXTRAS: no link-time optimisation (a slow serial link of the whole static library, and its false
# -Wstringop-overflow reports from libstdc++), no stripping.
pybind11_add_module(tmtrack_python NO_EXTRAS tmtrack_module.cpp)
set_target_properties(tmtrack_python PROPERTIES OUTPUT_NAME tmtrack
                                                LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
target_link_libraries(tmtrack_python PRIVATE tmtrack tmtrack_warnings)

# Installed beside the interpreter's own packages under the prefix (Debian: PREFIX/lib/python3.11/dist-packages,
# which /usr/bin/python3 reads for the prefix /usr/local).
set(TMTRACK_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Where `cmake --install` puts the Python module, relative to the prefix")
install(TARGETS tmtrack_python LIBRARY DESTINATION ${TMTRACK_PYTHON_INSTALL_DIR})

# The driver of distributed evaluations (`tmtrack eval --scheduler`, Dask) sits beside the module, in the build tree
# and installed; the CLI finds it there, relative to its own binary (so an installed prefix works wherever it is, build
# tree gone), and runs it with this interpreter.
configure_file(tmtrack_dask.py ${PROJECT_BINARY_DIR}/python/tmtrack_dask.py COPYONLY)
install(FILES tmtrack_dask.py DESTINATION ${TMTRACK_PYTHON_INSTALL_DIR})
if(IS_ABSOLUTE "${TMTRACK_PYTHON_INSTALL_DIR}")
  set(driver_from_installed_binary "${TMTRACK_PYTHON_INSTALL_DIR}")
else()  # the CLI is installed to PREFIX/bin (apps/tmtrack/CMakeLists.txt)
  file(RELATIVE_PATH driver_from_installed_binary /prefix/bin /prefix/${TMTRACK_PYTHON_INSTALL_DIR})
endif()
file(RELATIVE_PATH driver_from_build_binary ${PROJECT_BINARY_DIR}/apps/tmtrack ${PROJECT_BINARY_DIR}/python)
target_compile_definitions(tmtrack_cli PRIVATE TMTRACK_PYTHON_EXECUTABLE="${Python_EXECUTABLE}"
                           TMTRACK_DRIVER_FROM_INSTALLED_BINARY="${driver_from_installed_binary}"
                           TMTRACK_DRIVER_FROM_BUILD_BINARY="${driver_from_build_binary}")

# The Python tests (pytest, Debian's python3-pytest), one CTest test per file, in `make test`: the module from
# build/python, the CLI for the agreement tests.
if(TMTRACK_BUILD_TESTS)
  foreach(name api cli_agreement dask_eval dtm_thresholds perturbed_starts)
    add_test(NAME PyTmtrack.${name}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${name}.py)
    set_tests_properties(PyTmtrack.${name} PROPERTIES
                         ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;TMTRACK_CLI=$<TARGET_FILE:tmtrack_cli>;TMTRACK_BUILD_DIR=${PROJECT_BINARY_DIR}"
                         TIMEOUT 300)
  endforeach()
  # The README's printed example output is what the example prints (scripts/readme_examples.sh --update rewrites
  # it after a change of the boxes or scores).
  add_test(NAME ReadmeExamples COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/readme_examples.sh ${PROJECT_BINARY_DIR})
  set_tests_properties(ReadmeExamples PROPERTIES TIMEOUT 300)
endif()
