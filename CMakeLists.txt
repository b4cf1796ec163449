cmake_minimum_required(VERSION 3.20)
project(partflow VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PARTFLOW_NATIVE "Optimise for this machine's CPU (-march=native); off gives a portable binary" OFF)
option(PARTFLOW_TESTS "Build the tests" ON)
option(PARTFLOW_BENCH "Build the micro-benchmarks (Google Benchmark)" OFF)

find_package(OpenMP REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(nlohmann_json 3 REQUIRED)
find_package(tomlplusplus QUIET)
find_path(TOMLPP_INCLUDE toml++/toml.h REQUIRED)
find_path(CLI11_INCLUDE CLI/CLI.hpp REQUIRED)

# The commit of the sources, stamped at build time (cmake/git_commit.cmake;
# provenance in summary.json): once now so the file exists, then on every build.
set(PARTFLOW_GIT_COMMIT_CPP ${CMAKE_BINARY_DIR}/generated/partflow/git_commit.cpp)
execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${PARTFLOW_GIT_COMMIT_CPP}
                        -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake)
add_custom_target(partflow_git_commit
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${PARTFLOW_GIT_COMMIT_CPP}
                          -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
                  BYPRODUCTS ${PARTFLOW_GIT_COMMIT_CPP} COMMENT "partflow: stamping the git commit")
configure_file(src/partflow/version.hpp.in ${CMAKE_BINARY_DIR}/generated/partflow/version.hpp)

add_library(partflow_core
  ${PARTFLOW_GIT_COMMIT_CPP}
  src/partflow/io/config.cpp
  src/partflow/io/config_keys.cpp
  src/partflow/io/output.cpp
  src/partflow/io/checkpoint.cpp
  src/partflow/io/snapshot.cpp
  src/partflow/contact/contact_coefficients.cpp
  src/partflow/io/hdf5.cpp
  src/partflow/io/atomic_file.cpp
  src/partflow/io/xdmf.cpp
  src/partflow/io/lammps_dump.cpp
  src/partflow/io/particle_file.cpp
  src/partflow/sim/simulation.cpp
  src/partflow/sim/simd_force_pass.cpp
  src/partflow/run/initial_state.cpp
  src/partflow/run/plan.cpp
  src/partflow/run/prepare.cpp
  src/partflow/run/run_case.cpp
  src/partflow/measure/spectrum.cpp
  src/partflow/studies/reference_table.cpp)
target_include_directories(partflow_core PUBLIC src ${CMAKE_BINARY_DIR}/generated ${TOMLPP_INCLUDE} ${HDF5_INCLUDE_DIRS})
target_link_libraries(partflow_core PUBLIC OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES} PkgConfig::FFTW3)
add_dependencies(partflow_core partflow_git_commit)
# -fno-math-errno -fno-trapping-math: no errno branch after every sqrt (partflow never reads errno).
target_compile_options(partflow_core PUBLIC -Wall -Wextra -fno-math-errno -fno-trapping-math)
# toml++ is used header-only so that no shared-library version pinning is needed.
target_compile_definitions(partflow_core PUBLIC TOML_HEADER_ONLY=1)
if(PARTFLOW_NATIVE)
  target_compile_options(partflow_core PUBLIC -march=native)
endif()
# Google Highway (libhwy-dev): the SIMD force pass, compiled for several
# instruction sets and dispatched at run time (sim/simd_force_pass.cpp).
# No FMA contraction there, so that it forms the scalar kernel's roundings.
find_package(hwy CONFIG REQUIRED)
target_link_libraries(partflow_core PUBLIC hwy::hwy)
set_source_files_properties(src/partflow/sim/simd_force_pass.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)

add_executable(partflow src/partflow/cli/main.cpp)
target_include_directories(partflow PRIVATE ${CLI11_INCLUDE})
target_link_libraries(partflow PRIVATE partflow_core)

# Sweeps (docs/sweeps.md): points run as child `partflow run` processes;
# with MPI (Open MPI from Debian) `mpirun -n R partflow sweep` farms them out.
find_package(MPI COMPONENTS C QUIET)
option(PARTFLOW_MPI "Build the MPI task farm of partflow sweep (needs MPI; without it sweeps run locally)" ${MPI_C_FOUND})
add_library(partflow_sweep src/partflow/studies/babic1990.cpp src/partflow/studies/sweep_spec.cpp src/partflow/studies/sweep_table.cpp
                           src/partflow/studies/sweep_runner.cpp)
target_link_libraries(partflow_sweep PUBLIC partflow_core)
if(PARTFLOW_MPI)
  find_package(MPI COMPONENTS C REQUIRED)
  target_sources(partflow_sweep PRIVATE src/partflow/studies/sweep_mpi.cpp)
  target_link_libraries(partflow_sweep PRIVATE MPI::MPI_C)
  # The C API only: no C++ bindings (removed in MPI-3) to link.
  target_compile_definitions(partflow_sweep PRIVATE PARTFLOW_HAVE_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
endif()
target_sources(partflow PRIVATE src/partflow/cli/sweep_command.cpp)
target_link_libraries(partflow PRIVATE partflow_sweep)

if(PARTFLOW_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
option(PARTFLOW_FUZZ "Build the libFuzzer targets (needs clang; scripts/fuzz.sh)" OFF)
if(PARTFLOW_FUZZ)
  add_subdirectory(fuzz)
endif()
if(PARTFLOW_BENCH)
  add_subdirectory(bench)
endif()

# Particle-resolved DNS of gas flow through fixed sphere assemblies (docs/dns.md).
# Its own library: FFTW (threaded when fftw3_omp is there), OpenMP, HDF5, JSON, toml++; no DEM code.
add_library(partflow_dns
  src/partflow/dns/operators.cpp src/partflow/dns/spheres.cpp src/partflow/dns/solver.cpp
  src/partflow/dns/statistics.cpp src/partflow/dns/config.cpp src/partflow/dns/run.cpp
  src/partflow/dns/parallel.cpp)
target_include_directories(partflow_dns PUBLIC src ${TOMLPP_INCLUDE} ${HDF5_INCLUDE_DIRS})
target_link_libraries(partflow_dns PUBLIC OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES} PkgConfig::FFTW3)
target_compile_options(partflow_dns PRIVATE -Wall -Wextra -fno-math-errno -fno-trapping-math)
target_compile_definitions(partflow_dns PUBLIC TOML_HEADER_ONLY=1)
find_library(FFTW3_OMP_LIBRARY fftw3_omp)
if(FFTW3_OMP_LIBRARY)
  target_link_libraries(partflow_dns PUBLIC ${FFTW3_OMP_LIBRARY})
  target_compile_definitions(partflow_dns PRIVATE PARTFLOW_FFTW_THREADS=1)
endif()
# MPI slab decomposition of the DNS (docs/dns.md, "MPI"): built when MPI and fftw3_mpi (Debian's
# libfftw3-mpi-dev) are found; otherwise the serial solver alone, unchanged.
find_library(FFTW3_MPI_LIBRARY fftw3_mpi)
find_path(FFTW3_MPI_INCLUDE fftw3-mpi.h)
if(PARTFLOW_MPI AND MPI_C_FOUND AND FFTW3_MPI_LIBRARY AND FFTW3_MPI_INCLUDE)
  set(PARTFLOW_DNS_MPI ON)
  target_link_libraries(partflow_dns PUBLIC ${FFTW3_MPI_LIBRARY} MPI::MPI_C)
  target_include_directories(partflow_dns PRIVATE ${FFTW3_MPI_INCLUDE})
  target_compile_definitions(partflow_dns PRIVATE PARTFLOW_DNS_MPI=1 OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
else()
  set(PARTFLOW_DNS_MPI OFF)
endif()
message(STATUS "partflow dns: MPI slab decomposition ${PARTFLOW_DNS_MPI}")
target_sources(partflow PRIVATE src/partflow/cli/dns_command.cpp src/partflow/cli/dns_assembly.cpp)
target_link_libraries(partflow PRIVATE partflow_dns)
