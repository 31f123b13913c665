# The Python package's extension module fastfrenet._core (nanobind, statically linked against the planner layers),
# and its type stubs. Built by `pip install .` (pyproject.toml, scikit-build-core) or with -DFASTFRENET_PYTHON=ON.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE _nb)
if(NOT _nb EQUAL 0)
  message(FATAL_ERROR "FASTFRENET_PYTHON: nanobind is not installed for ${Python_EXECUTABLE} (pip install nanobind)")
endif()
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_core NB_STATIC src/module.cpp src/kernel_bindings.cpp src/planner_bindings.cpp)
target_link_libraries(_core PRIVATE fastfrenet::planner fastfrenet_flags)
# Editors complete the API from the stub, generated from the built module by nanobind's stubgen.
nanobind_add_stub(_core_stub MODULE _core OUTPUT _core.pyi PYTHON_PATH $<TARGET_FILE_DIR:_core> DEPENDS _core)

install(TARGETS _core LIBRARY DESTINATION fastfrenet COMPONENT python)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/_core.pyi DESTINATION fastfrenet COMPONENT python)
