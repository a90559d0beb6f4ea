find_package(GTest REQUIRED)
include(GoogleTest)

# C++ unit tests of the pure formulas behind our fixes (no simulation needed).
add_executable(unit_tests cpp/test_servo_law.cpp cpp/test_input_parsing.cpp
  cpp/test_contact_torque_law.cpp cpp/test_heat_conduction_law.cpp cpp/test_heat_flux_law.cpp
  cpp/test_energy_budget_law.cpp cpp/test_displacement_law.cpp)
target_link_libraries(unit_tests PRIVATE dryconv_fixes GTest::gtest_main)
gtest_discover_tests(unit_tests)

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
  test_figures
  test_package
  test_regression
  test_reliability
  test_reliability_cli
  test_faults)
foreach(name IN LISTS PYTHON_TESTS)
  add_test(NAME python.${name}
    COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
            ${CMAKE_CURRENT_SOURCE_DIR}/python/${name}.py)
  set_tests_properties(python.${name} PROPERTIES
    ENVIRONMENT "DRYCONV_DRIVER=$<TARGET_FILE:dryconv>;PYTHONPATH=${PROJECT_SOURCE_DIR}")
endforeach()
