find_package(GTest REQUIRED)
include(GoogleTest)

# C++ unit tests of the pure formulas behind our fixes (no simulation needed).
add_executable(unit_tests cpp/test_servo_law.cpp cpp/test_input_parsing.cpp
  cpp/test_contact_torque_law.cpp cpp/test_heat_conduction_law.cpp cpp/test_heat_flux_law.cpp
  cpp/test_energy_budget_law.cpp cpp/test_displacement_law.cpp cpp/test_hertz_contact.cpp
  cpp/test_output_layouts.cpp)
target_link_libraries(unit_tests PRIVATE dryconv_fixes GTest::gtest_main)
# "unit." prefix: `ctest -R unit` runs them all, apart from the python.* tests.
gtest_discover_tests(unit_tests TEST_PREFIX "unit.")

# Tests that run the driver on small inputs, one CTest test per pytest file so that CTest can
# run them in parallel. They find the driver through DRYCONV_DRIVER and the package dryconv
# of this checkout through PYTHONPATH.
set(PYTHON_TESTS
  test_params
  test_stats
  test_driver
  test_servo_cell
  test_contact_torques
  test_contact_torques_energy
  test_heat_conduction
  test_heat_physics
  test_heat_sheared
  test_bad_input
  test_checkpoints
  test_campaign
  test_hard_cases
  test_energy
  test_energy_budget
  test_grain_displacement
  test_vtk_views
  test_paraview
  test_figures
  test_package
  test_outputs
  test_regression
  test_accuracy_report
  test_naming
  test_layouts
  test_heat_guards
  test_energy_closure
  test_build_options
  test_launcher
  test_slurm_cluster
  test_studies
  test_reliability
  test_reliability_cli
  test_faults
  test_diffusion_cases
  test_box_tilt
  test_triclinic_sort)
foreach(name IN LISTS PYTHON_TESTS)
  add_test(NAME python.${name}
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/python/${name}.py)
  set_tests_properties(python.${name} PROPERTIES
    ENVIRONMENT "DRYCONV_DRIVER=$<TARGET_FILE:dryconv>;PYTHONPATH=${PROJECT_SOURCE_DIR}")
endforeach()

# The layout and the linters (tools/lint.sh, `make lint`).
add_test(NAME lint COMMAND bash ${PROJECT_SOURCE_DIR}/tools/lint.sh)
