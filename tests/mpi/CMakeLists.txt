# MPI build only (FPEG_MPI_ENABLED): every tests/mpi/test_*.py runs through
# Debian's python3 with FPEG_MPIEXEC (mpiexec) in its environment; label mpi.
file(GLOB FPEG_MPI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(src ${FPEG_MPI_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_test(NAME ${name} COMMAND ${FPEG_PYTHON} ${src})
  fpeg_test_env(${name})
  set_property(TEST ${name} APPEND PROPERTY ENVIRONMENT
               "FPEG_MPIEXEC=${MPIEXEC_EXECUTABLE}")
  set_tests_properties(${name} PROPERTIES LABELS mpi)
endforeach()
