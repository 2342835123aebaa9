bodybooth_library(bodybooth_link
  SOURCES tls.cpp connection.cpp listener.cpp
  DEPS bodybooth_wire bodybooth::asio)
