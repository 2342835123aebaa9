bodybooth_library(bodybooth_image SOURCES chroma.cpp image_file.cpp
                  DEPS bodybooth::opencv JPEG::JPEG)
