ftsim_test(test_campaign_stats SOURCES test_stats.cpp DEPS ftsim::campaign)
ftsim_test(test_campaign_store SOURCES test_store.cpp DEPS ftsim::campaign SQLite::SQLite3)
ftsim_test(test_campaign SOURCES test_campaign.cpp DEPS ftsim::campaign ftsim::app)
add_dependencies(test_campaign ftsim-coproc-fi)
# A campaign split over MPI ranks equals one process (mpirun from openmpi-bin).
find_program(FTSIM_MPIRUN mpirun)
if(FTSIM_MPIRUN)
  add_test(NAME campaign.mpi_equals_one_process
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_equals_one_process.sh $<TARGET_FILE:ftsim>
            ${FTSIM_MPIRUN} ${CMAKE_CURRENT_SOURCE_DIR}/tiny.yaml
            ${CMAKE_BINARY_DIR}/campaign-mpi-test 3
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
