add_subdirectory(vision)
add_subdirectory(voter)
add_subdirectory(coproc)
add_subdirectory(rh_proc)
