bodybooth_library(bodybooth_config
  SOURCES yaml_reader.cpp
  DEPS yaml-cpp)
