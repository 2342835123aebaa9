add_subdirectory(log)
add_subdirectory(geometry)
add_subdirectory(scan)
