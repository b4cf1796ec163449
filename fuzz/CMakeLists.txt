# libFuzzer targets (scripts/fuzz.sh; docs/testing.md), built with clang,
# AddressSanitizer and UndefinedBehaviorSanitizer, every report fatal
# (-fno-sanitize-recover: the first UBSan report ends the run as a finding).
# Each target compiles only the sources it needs, instrumented, so that the
# fuzz build stays short in CI; the checkpoint target needs the whole engine.
set(PARTFLOW_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
set(_src ${PROJECT_SOURCE_DIR}/src/partflow)

function(partflow_fuzzer name)
  add_executable(${name} ${ARGN})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated ${TOMLPP_INCLUDE}
                                             ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(${name} PRIVATE TOML_HEADER_ONLY=1)
  target_compile_options(${name} PRIVATE ${PARTFLOW_FUZZ_FLAGS})
  target_link_options(${name} PRIVATE ${PARTFLOW_FUZZ_FLAGS})
endfunction()

# The configuration loader (TOML + --set overrides) and the schedule it derives.
partflow_fuzzer(config_fuzzer config_fuzzer.cpp ${_src}/io/config.cpp ${_src}/io/config_keys.cpp
                ${_src}/contact/contact_coefficients.cpp ${_src}/run/plan.cpp)

# The readers of run.initial_file (io/particle_file): CSV and partflow HDF5 snapshots.
set(_reader_sources ${_src}/io/particle_file.cpp ${_src}/io/hdf5.cpp ${_src}/io/atomic_file.cpp)
partflow_fuzzer(particle_csv_fuzzer particle_csv_fuzzer.cpp ${_reader_sources})
partflow_fuzzer(snapshot_fuzzer snapshot_fuzzer.cpp ${_reader_sources})
target_link_libraries(particle_csv_fuzzer PRIVATE ${HDF5_C_LIBRARIES})
target_link_libraries(snapshot_fuzzer PRIVATE ${HDF5_C_LIBRARIES})

# The checkpoint of --resume (io/checkpoint and the load members of the engine): the whole core library.
get_target_property(_core_sources partflow_core SOURCES)
list(TRANSFORM _core_sources PREPEND ${PROJECT_SOURCE_DIR}/)
partflow_fuzzer(checkpoint_fuzzer checkpoint_fuzzer.cpp ${_core_sources})
target_link_libraries(checkpoint_fuzzer PRIVATE OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES}
                                                PkgConfig::FFTW3)
