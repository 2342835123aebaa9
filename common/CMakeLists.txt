add_subdirectory(log)
add_subdirectory(sys)
add_subdirectory(geometry)
add_subdirectory(scan)
