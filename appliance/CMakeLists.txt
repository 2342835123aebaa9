add_subdirectory(vision)
add_subdirectory(pipeline)
add_subdirectory(booth)
add_subdirectory(app)
