# libFuzzer targets (scripts/fuzz.sh; docs/testing.md), built with clang,
# AddressSanitizer and UndefinedBehaviorSanitizer, every report fatal
# (-fno-sanitize-recover: the first UBSan report ends the run as a finding).
# The targets compile only the sources they need, each source once, so that
# the fuzz build stays short in CI; the checkpoint target needs the engine.
set(PARTFLOW_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all)
set(_src ${PROJECT_SOURCE_DIR}/src/partflow)

function(partflow_fuzz_settings target)
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated ${TOMLPP_INCLUDE}
                                               ${HDF5_INCLUDE_DIRS})
  target_compile_definitions(${target} PRIVATE TOML_HEADER_ONLY=1)
  target_compile_options(${target} PRIVATE ${PARTFLOW_FUZZ_FLAGS})
  target_link_libraries(${target} PRIVATE OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES}
                                          PkgConfig::FFTW3 hwy::hwy)
endfunction()

# Sources shared by the targets, as object libraries (instrumented: -fsanitize=fuzzer compiles as fuzzer-no-link).
set(_config_sources ${_src}/io/config.cpp ${_src}/io/config_keys.cpp ${_src}/contact/contact_coefficients.cpp
                    ${_src}/run/plan.cpp)
set(_reader_sources ${_src}/io/particle_file.cpp ${_src}/io/hdf5.cpp ${_src}/io/atomic_file.cpp)
get_target_property(_core_sources_listed partflow_core SOURCES)
set(_core_sources)  # relative to the source tree, but the generated git_commit.cpp is absolute
foreach(_s IN LISTS _core_sources_listed)
  if(IS_ABSOLUTE "${_s}")
    list(APPEND _core_sources "${_s}")
  else()
    list(APPEND _core_sources "${PROJECT_SOURCE_DIR}/${_s}")
  endif()
endforeach()
list(REMOVE_ITEM _core_sources ${_config_sources} ${_reader_sources})
add_library(partflow_fuzz_config OBJECT ${_config_sources})
add_library(partflow_fuzz_readers OBJECT ${_reader_sources})
add_library(partflow_fuzz_engine OBJECT ${_core_sources})
add_dependencies(partflow_fuzz_engine partflow_git_commit)
foreach(_lib partflow_fuzz_config partflow_fuzz_readers partflow_fuzz_engine)
  partflow_fuzz_settings(${_lib})
endforeach()

function(partflow_fuzzer name)
  add_executable(${name} ${ARGN})
  partflow_fuzz_settings(${name})
  target_link_options(${name} PRIVATE ${PARTFLOW_FUZZ_FLAGS})
endfunction()

# The configuration loader (TOML + --set overrides) and the schedule it derives.
partflow_fuzzer(config_fuzzer config_fuzzer.cpp $<TARGET_OBJECTS:partflow_fuzz_config>)
# The readers of run.initial_file (io/particle_file): CSV and partflow HDF5 snapshots.
partflow_fuzzer(particle_csv_fuzzer particle_csv_fuzzer.cpp $<TARGET_OBJECTS:partflow_fuzz_readers>)
partflow_fuzzer(snapshot_fuzzer snapshot_fuzzer.cpp $<TARGET_OBJECTS:partflow_fuzz_readers>)
# The checkpoint of --resume (io/checkpoint and the load members of the engine): the whole core library.
partflow_fuzzer(checkpoint_fuzzer checkpoint_fuzzer.cpp $<TARGET_OBJECTS:partflow_fuzz_config>
                $<TARGET_OBJECTS:partflow_fuzz_readers> $<TARGET_OBJECTS:partflow_fuzz_engine>)
