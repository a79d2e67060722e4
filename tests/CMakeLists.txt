add_subdirectory(vision)
add_subdirectory(rh_proc)
