bodybooth_library(bodybooth_image SOURCES chroma.cpp DEPS bodybooth::opencv)
