bodybooth_library(bodybooth_log SOURCES log.cpp)
