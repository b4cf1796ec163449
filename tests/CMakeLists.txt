find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests mirror the source tree; validation tests (against the papers)
# live in tests/validation and are named after the paper.
file(GLOB_RECURSE PARTFLOW_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
add_executable(partflow_unit_tests ${PARTFLOW_UNIT_TESTS})
target_link_libraries(partflow_unit_tests PRIVATE partflow_core partflow_sweep GTest::gtest_main)
target_compile_definitions(partflow_unit_tests PRIVATE PARTFLOW_BINARY="$<TARGET_FILE:partflow>"
                           PARTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_compile_definitions(partflow_unit_tests PRIVATE PARTFLOW_TEST_HAVE_MPI=$<BOOL:${PARTFLOW_MPI}>)
gtest_discover_tests(partflow_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

file(GLOB PARTFLOW_VALIDATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/validation/*_test.cpp)
if(PARTFLOW_VALIDATION_TESTS)
  add_executable(partflow_validation_tests ${PARTFLOW_VALIDATION_TESTS})
  target_link_libraries(partflow_validation_tests PRIVATE partflow_core partflow_sweep GTest::gtest_main)
  target_compile_definitions(partflow_validation_tests PRIVATE PARTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             PARTFLOW_BINARY="$<TARGET_FILE:partflow>")
  add_dependencies(partflow_validation_tests partflow)  # error_bars_test runs the binary
  gtest_discover_tests(partflow_validation_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS validation)
endif()
add_subdirectory(python)

# Include directions of src/partflow folders (ARCHITECTURE.md, "Layers").
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME layers.includes_point_down
         COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/layers/check_layers.py ${PROJECT_SOURCE_DIR}/src)
set_tests_properties(layers.includes_point_down PROPERTIES LABELS unit TIMEOUT 60)

# PR-DNS tests (tests/unit/dns), their own executable so they build without the DEM engine.
file(GLOB PARTFLOW_DNS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/dns/*_dnstest.cpp)
add_executable(partflow_dns_tests ${PARTFLOW_DNS_TESTS})
target_link_libraries(partflow_dns_tests PRIVATE partflow_dns GTest::gtest_main)
target_compile_definitions(partflow_dns_tests PRIVATE PARTFLOW_BINARY="$<TARGET_FILE:partflow>"
                           PARTFLOW_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# One thread: the cases are small, and spinning OpenMP threads on a busy CI box cost more than they give.
gtest_discover_tests(partflow_dns_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "-DnsValidation.*"
                     PROPERTIES LABELS dns ENVIRONMENT OMP_NUM_THREADS=1)
# The PR-DNS validation tier (tens of seconds of wall time): label validation (ctest -L validation -R Dns).
gtest_discover_tests(partflow_dns_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "DnsValidation.*"
                     PROPERTIES LABELS validation ENVIRONMENT OMP_NUM_THREADS=1)
