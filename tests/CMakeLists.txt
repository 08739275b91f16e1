# Every tests/test_*.c is a unit-test program; every tests/test_*.py runs
# through Debian's /usr/bin/python3 (it imports h5py/xarray); every
# tests/test_*.sh through bash.  All get FPEG_BIN, FPEG_SOURCE_DIR and a
# scratch FPEG_TEST_TMP in their environment.
set(FPEG_PYTHON /usr/bin/python3 CACHE FILEPATH "Python that imports h5py and xarray")

file(GLOB FPEG_C_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.c)
file(GLOB FPEG_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
file(GLOB FPEG_SH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.sh)

add_library(fpeg_testutil STATIC ${CMAKE_CURRENT_SOURCE_DIR}/testutil.c)
target_include_directories(fpeg_testutil PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fpeg_testutil PUBLIC fpeg_lib)

# fpeg_fault: the fpeg command with the fault-injection hooks (src/fault.h)
# compiled in, for tests/test_fault.py; the shipped fpeg has none.
list(TRANSFORM FPEG_LIB_SOURCES PREPEND ${CMAKE_SOURCE_DIR}/
     OUTPUT_VARIABLE FPEG_FAULT_SOURCES)
add_executable(fpeg_fault ${FPEG_FAULT_SOURCES} ${FPEG_CLI_SOURCES})
target_include_directories(fpeg_fault PRIVATE ${CMAKE_SOURCE_DIR}/include
                           ${CMAKE_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
target_compile_definitions(fpeg_fault PRIVATE
  $<TARGET_PROPERTY:fpeg_obj,COMPILE_DEFINITIONS>)
target_compile_options(fpeg_fault PRIVATE ${FPEG_WARNINGS} ${FPEG_OPT}
                       ${FPEG_FAULT_FLAGS})
target_link_libraries(fpeg_fault PRIVATE ${FPEG_LIB_DEPS})
if(FPEG_MPI_ENABLED) # the MPI build's CLI calls the rank driver
  target_sources(fpeg_fault PRIVATE ${FPEG_MPI_SOURCES})
  target_compile_definitions(fpeg_fault PRIVATE FPEG_HAVE_MPI=1)
endif()

function(fpeg_test_env name)
  set_tests_properties(${name} PROPERTIES ENVIRONMENT
    "FPEG_BIN=$<TARGET_FILE:fpeg>;FPEG_FAULT_BIN=$<TARGET_FILE:fpeg_fault>;FPEG_BUILD_DIR=${CMAKE_BINARY_DIR};FPEG_SOURCE_DIR=${CMAKE_SOURCE_DIR};FPEG_PYTHON=${FPEG_PYTHON};FPEG_TEST_TMP=${CMAKE_CURRENT_BINARY_DIR}/tmp_${name}"
    TIMEOUT 600)
endfunction()

foreach(src ${FPEG_C_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/src ${HDF5_INCLUDE_DIRS})
  target_compile_options(${name} PRIVATE ${FPEG_WARNINGS} ${FPEG_OPT})
  target_link_libraries(${name} PRIVATE fpeg_testutil)
  add_test(NAME ${name} COMMAND ${name})
  fpeg_test_env(${name})
  set_tests_properties(${name} PROPERTIES LABELS unit)
endforeach()

foreach(src ${FPEG_PY_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME ${name} COMMAND ${FPEG_PYTHON} ${src})
  fpeg_test_env(${name})
  set_tests_properties(${name} PROPERTIES LABELS integration)
endforeach()

foreach(src ${FPEG_SH_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME ${name} COMMAND bash ${src})
  fpeg_test_env(${name})
  set_tests_properties(${name} PROPERTIES LABELS integration)
endforeach()

# Fuzz harnesses (tests/fuzz/README.md): built here in replay mode and run
# over their seed corpus (label unit, so the sanitizer build replays it too).
# The spec replay runs in the CSV corpus, where relative `cases:` files are.
foreach(target spec csv)
  add_executable(fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_main.c
                 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/fuzz_${target}.c)
  target_include_directories(fuzz_${target} PRIVATE ${CMAKE_SOURCE_DIR}/src)
  target_compile_options(fuzz_${target} PRIVATE ${FPEG_WARNINGS} ${FPEG_OPT})
  target_link_libraries(fuzz_${target} PRIVATE fpeg_lib)
  add_test(NAME fuzz_replay_${target}
           COMMAND fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/csv)
  fpeg_test_env(fuzz_replay_${target})
  set_tests_properties(fuzz_replay_${target} PROPERTIES LABELS unit)
endforeach()
