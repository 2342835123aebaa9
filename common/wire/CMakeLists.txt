# The wire schema, compiled by protoc into the build tree (common/wire/bodybooth.pb.h). The
# generated code is built without the project's warnings and its header included as a
# system header.
add_library(bodybooth_wire_proto STATIC bodybooth.proto)
protobuf_generate(TARGET bodybooth_wire_proto LANGUAGE cpp
                  PROTOC_OUT_DIR ${PROJECT_BINARY_DIR}/common/wire)
target_include_directories(bodybooth_wire_proto SYSTEM PUBLIC ${PROJECT_BINARY_DIR})
target_link_libraries(bodybooth_wire_proto PUBLIC protobuf::libprotobuf)
set_target_properties(bodybooth_wire_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)

bodybooth_library(bodybooth_wire
  SOURCES frame.cpp package.cpp
  DEPS bodybooth_wire_proto bodybooth_scan)
