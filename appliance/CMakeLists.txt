add_subdirectory(vision)
add_subdirectory(pipeline)
add_subdirectory(app)
