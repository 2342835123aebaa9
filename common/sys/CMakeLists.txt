bodybooth_library(bodybooth_sys SOURCES memory.cpp digest.cpp DEPS OpenSSL::Crypto)
