# The Python package's extension module, mixedloop._core (nanobind), and its type stubs.
# Built by `pip install .` (scikit-build-core, pyproject.toml) with MIXEDLOOP_BUILD_PYTHON=ON.
find_package(Python 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# One translation unit: the bindings are heavy to compile (Eigen, nanobind), keep them in one.
# NOMINSIZE: nanobind compiles for size (-Os) by default, which made the step loop about 3 times
# slower than the same code in the C++ benchmarks (bench/python/step_loop.py).
nanobind_add_module(_core NB_STATIC NOMINSIZE src/core.cpp)
target_link_libraries(_core PRIVATE mixedloop::mixedloop)
# The bounded file reader of mixedloop_io (src/input_file.hpp), for read_config_text.
target_include_directories(_core PRIVATE ${PROJECT_SOURCE_DIR}/src)
# In a folder named as the package, so that the stub generator imports it as mixedloop._core.
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/stubpath/mixedloop)

nanobind_add_stub(_core_stub
  MODULE mixedloop._core
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/_core.pyi
  MARKER_FILE ${CMAKE_CURRENT_BINARY_DIR}/py.typed
  PYTHON_PATH ${CMAKE_CURRENT_BINARY_DIR}/stubpath
  DEPENDS _core)

install(TARGETS _core LIBRARY DESTINATION mixedloop)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/_core.pyi ${CMAKE_CURRENT_BINARY_DIR}/py.typed
        DESTINATION mixedloop)
