bodybooth_library(bodybooth_seal SOURCES seal.cpp DEPS bodybooth_wire OpenSSL::Crypto)
