bodybooth_library(bodybooth_screen
  SOURCES screen.cpp
  DEPS bodybooth_static_files bodybooth_link bodybooth_log)
# The page, installed where the appliance package serves it from (screen.cpp's default for
# `screen.assets`); the build tree's copy is assets/ itself.
install(DIRECTORY assets/ DESTINATION share/bodybooth/screen COMPONENT appliance)
