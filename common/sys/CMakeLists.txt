bodybooth_library(bodybooth_sys SOURCES memory.cpp)
