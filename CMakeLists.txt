cmake_minimum_required(VERSION 3.16)
project(dryconv LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(MPI REQUIRED COMPONENTS CXX)

# Debian's LIGGGHTS 3.8 (libliggghts-dev): headers in /usr/include/liggghts, library libliggghts.
find_path(LIGGGHTS_INCLUDE_DIR lammps.h PATH_SUFFIXES liggghts REQUIRED)
find_library(LIGGGHTS_LIBRARY liggghts REQUIRED)
add_library(liggghts::liggghts UNKNOWN IMPORTED)
set_target_properties(liggghts::liggghts PROPERTIES
  IMPORTED_LOCATION "${LIGGGHTS_LIBRARY}"
  INTERFACE_INCLUDE_DIRECTORIES "${LIGGGHTS_INCLUDE_DIR}")

# Our fixes, registered by the driver. No -D flags: the library is built LAMMPS_SMALLBIG (the
# header default) without the superquadric/non-spherical flags that change class layouts.
add_library(dryconv_fixes
  fixes/register_styles.cpp
  fixes/fix_stress_servo.cpp
  fixes/fix_contact_torques.cpp
  fixes/compute_coordination.cpp
  fixes/fix_heat_contact_conduction.cpp
  fixes/compute_heat_fluxes.cpp
  fixes/fix_energy_budget.cpp
  fixes/fix_displacement_y.cpp
  fixes/output_layouts.cpp)
target_include_directories(dryconv_fixes PUBLIC fixes)
target_link_libraries(dryconv_fixes PUBLIC liggghts::liggghts MPI::MPI_CXX)
# No errno from sqrt: lets the compiler inline it in the contact loops (we never read errno).
target_compile_options(dryconv_fixes PRIVATE -Wall -Wextra -Wno-unused-parameter -fno-math-errno)
# The contact-torque kernel selects between the outcomes of a spring (at its cap or not) in SIMD
# lanes: the compiler may only compute both outcomes if floating point cannot trap (it never
# does here; values are unchanged), and must not sink the terms of one outcome back under a
# branch first. It is also built for AVX2 and AVX-512, which have FMA: no contraction, so that
# every CPU gets the same bits.
set_source_files_properties(fixes/fix_contact_torques.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-trapping-math;-fno-tree-sink;-ffp-contract=off")

add_executable(dryconv fixes/main.cpp)
target_link_libraries(dryconv PRIVATE dryconv_fixes)
# The names of our styles' global vectors (output_layouts.h), for the Python side to read.
add_custom_command(TARGET dryconv POST_BUILD
  COMMAND $<TARGET_FILE:dryconv> -layouts > ${CMAKE_BINARY_DIR}/layouts.json
  BYPRODUCTS ${CMAKE_BINARY_DIR}/layouts.json
  COMMENT "Writing layouts.json")

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
