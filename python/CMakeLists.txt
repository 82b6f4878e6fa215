# The Python module: build/python/celldry/ holds the package (python/celldry/*.py, the plotting
# script as _plot.py) and its compiled part _celldry. Importable once build/python is on
# sys.path: scripts/setup-python.sh writes a .pth file for it, or set PYTHONPATH.
# Debian's python3 and its pybind11 (pybind11-dev installs the CMake package).
# Debian's interpreter, whose packages (numpy, matplotlib, the readers) the set-up installs, even
# where another python3 comes first on PATH; -DPython3_EXECUTABLE=... chooses another.
if(NOT Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
set(CELLDRY_PYTHON_EXECUTABLE ${Python3_EXECUTABLE} CACHE INTERNAL "the interpreter of the module and its tests")

set(CELLDRY_PYTHON_PACKAGE ${PROJECT_BINARY_DIR}/python/celldry)
# NO_EXTRAS: no link-time optimisation (the engine is the static celldry_lib, compiled without it)
pybind11_add_module(_celldry NO_EXTRAS module.cpp)
target_compile_options(_celldry PRIVATE ${CELLDRY_WARNINGS})
target_link_libraries(_celldry PRIVATE celldry_lib)
set_target_properties(_celldry PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CELLDRY_PYTHON_PACKAGE})

# the pure-Python files, copied next to the compiled part whenever they change
set(CELLDRY_PYTHON_FILES ${CMAKE_CURRENT_SOURCE_DIR}/celldry/__init__.py)
set(copied)
foreach(f ${CELLDRY_PYTHON_FILES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${CELLDRY_PYTHON_PACKAGE}/${name}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${CELLDRY_PYTHON_PACKAGE}/${name}
                     DEPENDS ${f})
  list(APPEND copied ${CELLDRY_PYTHON_PACKAGE}/${name})
endforeach()
add_custom_command(OUTPUT ${CELLDRY_PYTHON_PACKAGE}/_plot.py
                   COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_CURRENT_SOURCE_DIR}/celldry_plot.py
                           ${CELLDRY_PYTHON_PACKAGE}/_plot.py
                   DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/celldry_plot.py)
add_custom_target(celldry_python ALL DEPENDS ${copied} ${CELLDRY_PYTHON_PACKAGE}/_plot.py _celldry)
