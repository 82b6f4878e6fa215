find_package(GTest REQUIRED)
include(GoogleTest)

function(celldry_test name)
  add_executable(${name} ${name}.cpp)
  target_compile_options(${name} PRIVATE ${CELLDRY_WARNINGS})
  target_link_libraries(${name} PRIVATE celldry_lib GTest::gtest GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARGN}")
endfunction()

# one test per physical term (physics/<term>.hpp)
celldry_test(test_sph_kernel unit)
celldry_test(test_sph_fluid unit)
celldry_test(test_stiff_bond unit)
celldry_test(test_contraction unit)
celldry_test(test_dashpot unit)
celldry_test(test_bending unit)
celldry_test(test_wall_fluid unit)
celldry_test(test_turgor_traction unit)
celldry_test(test_mass_transfer unit)
celldry_test(test_fluid_consistency unit)
celldry_test(test_summation_density unit)
celldry_test(test_wall_images unit)
celldry_test(test_water_loss unit)
celldry_test(test_tissue unit)
celldry_test(test_voronoi unit)
celldry_test(test_compress unit)
# the optimised kernels against the reference implementation
celldry_test(test_reference unit)
celldry_test(test_neighbours unit)
celldry_test(test_forces unit)
celldry_test(test_config unit)
celldry_test(test_geometry unit)
celldry_test(test_metrics unit)
celldry_test(test_dump unit)
celldry_test(test_concurrent unit)
celldry_test(test_team_barrier unit)
celldry_test(test_cpus unit)
celldry_test(test_size unit)
celldry_test(test_study unit)
celldry_test(test_membrane validation)
celldry_test(test_cell long)
celldry_test(test_series long)
celldry_test(test_relaxation long)
celldry_test(test_precision long)
celldry_test(test_cells long)
celldry_test(test_fluid_density long)
celldry_test(test_trust long)
celldry_test(test_tissue_series long)
celldry_test(test_compress_series long)

add_test(NAME cli_refuses_bad_input
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors.sh $<TARGET_FILE:celldry> ${CMAKE_CURRENT_BINARY_DIR}/cli-tmp)
set_tests_properties(cli_refuses_bad_input PROPERTIES LABELS unit)

add_test(NAME plot_figures
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.sh $<TARGET_FILE:celldry> ${CMAKE_CURRENT_BINARY_DIR}/plot-tmp)
set_tests_properties(plot_figures PROPERTIES LABELS long ENVIRONMENT "PATH=/usr/bin:/bin")

celldry_test(test_restart long)
add_test(NAME series_resumes_after_kill
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume_test.sh $<TARGET_FILE:celldry> ${CMAKE_CURRENT_BINARY_DIR}/resume-tmp)
set_tests_properties(series_resumes_after_kill PROPERTIES LABELS long)

# the Python module (pytest), and the result files opened by VTK, ParaView, LAMMPS and ASE
if(CELLDRY_BUILD_PYTHON)
  foreach(suite module readers examples)
    add_test(NAME python_${suite}
             COMMAND ${CELLDRY_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider --basetemp=${CMAKE_CURRENT_BINARY_DIR}/pytest-${suite}
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${suite}.py)
    set_tests_properties(python_${suite} PROPERTIES LABELS python
                         ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;CELLDRY_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  endforeach()
endif()
